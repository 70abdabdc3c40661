"""Every study's --help states its time on this kind of machine and offers --quick, which
runs it at one seed (seed 0)."""

from __future__ import annotations

import pytest

from lbcl_mj.cli import main
from lbcl_mj.cli.studies import STUDIES, StudyCommand

SEEN: list = []


def fake_study(seeds, execution, progress=None):
    SEEN.append(list(seeds))
    return seeds


def fake_writer(result, out) -> str:
    (out / "fake.md").write_text(f"seeds {result}\n")
    return f"seeds {result}"


@pytest.fixture
def fake():
    STUDIES["fake-study"] = StudyCommand(
        name="fake-study", help="a study for the test", study=f"{__name__}:fake_study",
        writer=f"{__name__}:fake_writer", stem="fake", seeds="7", seed_s=40.0,
    )  # fmt: skip
    yield
    STUDIES.pop("fake-study")


@pytest.mark.parametrize("name", [n for n, c in STUDIES.items()])
def test_every_study_help_states_its_time_and_offers_quick(name, capsys):
    assert main([name, "--help"]) == 0
    text = " ".join(capsys.readouterr().out.split())
    assert "--quick" in text
    if STUDIES[name].seed_s is not None:
        assert "Time on a quiet 2-core machine: ≈" in text and "a seed" in text


def test_quick_runs_one_seed_and_the_help_scales_the_time(fake, tmp_path, capsys):
    assert main(["fake-study", "--help"]) == 0
    text = " ".join(capsys.readouterr().out.split())
    assert "≈ 5 min at the default 7 seeds (≈ 40 s a seed" in text
    assert main(["fake-study", "--quick", "--out", str(tmp_path / "q")]) == 0
    assert main(["fake-study", "--out", str(tmp_path / "all")]) == 0
    assert SEEN[-2:] == [[0], list(range(7))]


def test_set_and_duration_reach_every_run_of_a_study_before_its_own_variants(monkeypatch):
    """--set and --duration on a study: every job carries them first, so the study's own
    variant of a key (margin's k1 and delay) still wins; the study's own scenario loads see
    them too (margin's analytic map reads k1, α1 and the control period)."""
    import lbcl_mj.studies.margin as margin

    seen = {}

    def capture(jobs, workers, progress=None):
        seen["jobs"] = list(jobs)
        return [{"metrics": {}} for _ in jobs]

    monkeypatch.setattr(margin, "run_jobs", capture)
    monkeypatch.setattr(margin, "MarginMap", lambda **kw: kw)
    out = margin.margin_study([0], changes={"sim.duration": 5.0, "gains.k1": 99.0})
    jobs = seen["jobs"]
    assert jobs and all(j.changes[:2] == (("sim.duration", 5.0), ("gains.k1", 99.0)) for j in jobs)
    assert {dict(j.changes)["gains.k1"] for j in jobs} == set(margin.K1)  # the study's k1 wins
    assert set(out["runs"]) == {(k1, d, law) for k1 in margin.K1 for d in margin.DELAYS
                                for law in margin.LAWS}  # fmt: skip


def test_a_study_that_takes_no_changes_refuses_set(fake, tmp_path, capsys):
    assert main(["fake-study", "--set", "sim.duration=2", "--out", str(tmp_path / "f")]) == 2
    assert "fake-study takes no --set or --duration" in capsys.readouterr().err

"""The excitation study end to end on two families, two seeds, shortened: its tables, its
intervals, and what coverage means."""

from __future__ import annotations

import dataclasses

from lbcl_mj.report.excitation import write_excitation
from lbcl_mj.studies.excitation import FAMILIES, PLANTS, excitation_study, study_scenarios


def test_the_families_are_shipped_for_both_plants():
    paths = study_scenarios()
    assert len(paths) == len(FAMILIES) * len(PLANTS) and all(p.is_file() for p in paths)


def test_the_study_writes_its_tables_and_coverage_grows_with_excitation(tmp_path, monkeypatch):
    import lbcl_mj.studies.excitation as ex
    from lbcl_mj.scenario import parse

    original = parse.load_scenario

    def short(path, changes=None):  # every run of the study 20 s long
        return original(path, {**(changes or {}), "sim.duration": 20.0})

    monkeypatch.setattr(ex, "load_scenario", short)
    monkeypatch.setattr("lbcl_mj.studies.jobs.load_scenario", short)
    paths = [p for p in study_scenarios() if p.stem in ("paper_circle", "paper_multisine_2")]
    study = excitation_study([0, 1], workers=1, scenarios=paths)
    text = write_excitation(study, tmp_path)
    assert (tmp_path / "excitation.csv").read_text().count("\n") == 1 + 2 * len(ex.VARIANTS)
    assert "Wilson 95 %" in text and "best fit θ*_traj" in text and "circle" in text
    assert "Against the tuned baseline and the comparators" in text and "learned nothing" in text
    for variant in ("rbf_cl", "rbf_cl γ3 = 0", "alg1 tuned", "baseline tuned", "alg1 exact q̈"):
        assert len(study.rows[str(paths[0]), variant]) == 2, variant
    exact, observed = (study.rows[str(paths[1]), v][0] for v in ("alg1 exact q̈", "alg1"))
    assert exact["f_band0"] != observed["f_band0"]  # the oracle changed the run
    circle, multi = (study.rows[str(p), "alg1"] for p in paths)
    assert all(m["coverage1"] < n["coverage1"] for m, n in zip(circle, multi, strict=True))
    assert dataclasses.is_dataclass(study) and set(study.best) == {str(p) for p in paths}

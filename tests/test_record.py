"""The scenario's multi-seed record (studies/record.py): kept by ``compare --record``, shown
with its intervals by a one-seed comparison of the same scenario, and never by another."""

from __future__ import annotations

import json

import pytest
from conftest import REPO

from lbcl_mj.cli import main
from lbcl_mj.report.compare import report_text, summary
from lbcl_mj.scenario import load_scenario
from lbcl_mj.studies.compare import compare
from lbcl_mj.studies.record import read_record, record_path, write_record

ARM = REPO / "scenarios/arm/circular.toml"
SEEDS = [0, 1, 2, 3, 4]


def _scenario(tmp_path, duration: float = 2.0):
    text = ARM.read_text().replace("duration = 100.0", f"duration = {duration}")
    path = tmp_path / "arm_short.toml"
    path.write_text(text.replace("../../models/", (REPO / "models").as_posix() + "/"))
    return path


@pytest.fixture(scope="module")
def recorded(tmp_path_factory):
    """A five-seed comparison kept as its scenario's record, then one seed of the same."""
    path = _scenario(tmp_path_factory.mktemp("record"))
    many = compare(path, SEEDS, workers=2)
    written = write_record(many, many.code)
    one = compare(path, [0], workers=1)
    return path, many, written, one


def test_a_one_seed_comparison_shows_the_record_with_its_intervals(recorded, tmp_path):
    path, many, written, one = recorded
    assert written == record_path(many.scenario) == path.with_suffix(".record.json")
    assert one.record["record"]["seeds"] == SEEDS and one.record["note"] is None
    # the record's table is the five-seed comparison's own improvement table
    table = report_text(many).split("Improvement over the tuned baseline, both tuned")[1]
    rows = [line for line in table.splitlines() if line.startswith("| Algorithm 1 |")]
    md = report_text(one)
    assert "The scenario's record, 5 seeds (seeds 0–4" in md and rows[0] in md
    assert " to " in rows[0].split("|")[2]  # an interval: "68.8 % (61 % to 72 %)"
    text = summary(one, tmp_path)
    assert "record over 5 seeds" in text and "One seed moves these numbers" in text
    assert len(text.splitlines()) <= 22
    # the comparison with the seeds itself does not repeat it
    assert "The scenario's record" not in report_text(many)


def test_the_report_opens_with_its_answer_and_verdicts(recorded):
    """report.md's summary comes before the first table: each law's lowest error near the
    data and over Ω, the interval the seeds give (the record's for one seed, its own for
    many) and the verdicts."""
    _path, many, _written, one = recorded
    for cmp, trust in ((one, "Over the scenario's record, 5 seeds"), (many, "Over these 5 seeds")):
        md = report_text(cmp)
        summary_part = md.split("## Summary")[1].split("## The runs")[0]
        assert md.index("## Summary") < md.index("| parameter |")
        assert "**Near the data**" in summary_part and "**Over Ω**" in summary_part
        assert trust in summary_part and "Algorithm 1 tuned is better than" in summary_part
        assert " to " in summary_part.split(trust)[1]  # an interval
        verdicts = summary_part.split("Verdicts: ")[1]
        assert "not learned near the data" in verdicts and "the integration rule" in verdicts
        # 2 s runs: the stack starts at t_Δ = 3 s, so the laws are within 10 % of f̂ ≡ 0
        assert "Algorithm 1" in verdicts.split(";")[0]


def test_a_record_of_another_scenario_or_code_is_marked_or_not_shown(recorded):
    path, many, written, _one = recorded
    (path.parent / "other").mkdir()
    other = _scenario(path.parent / "other", 3.0)
    other.with_suffix(".record.json").write_text(written.read_text())
    scale = dict(many.tuning["scale"])
    shown = read_record(load_scenario(other), scale, many.code)
    assert shown["record"] is None and "another version of the scenario" in shown["note"]
    stale = read_record(load_scenario(path), scale, "other code")
    assert stale["record"] is not None and "refresh with" in stale["note"]
    retuned = read_record(load_scenario(path), {**scale, "alg1": 1.0}, many.code)
    assert retuned["record"] is None and "another tuning" in retuned["note"]
    changed = read_record(load_scenario(path, {"sim.duration": 1.0}), scale, many.code)
    assert changed["record"] is None and "--set" in changed["note"]


def test_an_unreadable_record_is_ignored_with_a_note_naming_it(tmp_path):
    path = _scenario(tmp_path)
    path.with_suffix(".record.json").write_text("{ not json")
    got = read_record(load_scenario(path), None, "code")
    assert got["record"] is None and str(path.with_suffix(".record.json")) in got["note"]
    path.with_suffix(".record.json").write_text(json.dumps({"format": 99}))
    assert "not a record of format 1" in read_record(load_scenario(path), None, "code")["note"]


def test_record_needs_seeds_and_is_refused_before_any_run(tmp_path, capsys):
    path = _scenario(tmp_path)
    out = tmp_path / "out"
    assert main(["compare", str(path), "--seeds", "2", "--record", "--out", str(out)]) != 0
    assert "--seeds 5 or more" in capsys.readouterr().err and not out.exists()


def test_a_one_seed_sign_the_record_contradicts_is_marked(recorded):
    """An improvement over the baseline whose sign the record's seeds reverse gets a † and the
    record's median beneath the table; without a record, no mark."""
    import copy

    from lbcl_mj.report.compare import table
    from lbcl_mj.scoring.metrics import improvement

    _path, _many, _written, one = recorded
    rec = copy.deepcopy(one.record["record"])
    mine = improvement(one.runs["alg1"][0]["rms_f"], one.runs["baseline"][0]["rms_f"])
    assert abs(mine) > 1e-3
    laws = rec["laws"]
    for m, b in zip(laws["alg1"]["published"], laws["baseline"]["published"], strict=True):
        m["rms_f"] = b["rms_f"] * (1.5 if mine > 0 else 0.5)  # the record: the other sign
    md = table(one.runs, rec)
    row = md.split("| RMS ‖f − f̂‖ along the run [rad/s²] |")[1].splitlines()[1]
    assert row.split("|")[2].strip().endswith("†")  # Algorithm 1's cell
    note = md.split("† The scenario's record gives the opposite sign")[1]
    assert "Algorithm 1, RMS ‖f − f̂‖ along the run: " in note and "over 5 seeds" in note
    assert "†" not in table(one.runs)


def test_figures_have_captions_and_a_late_drift_is_said(recorded):
    from pathlib import Path

    from lbcl_mj.report.compare import CAPTIONS, _drift_lines

    _path, _many, _written, one = recorded
    md = report_text(one, [Path("band_errors.png"), Path("input.png")])
    assert f"![band_errors](band_errors.png)\n\n*{CAPTIONS['band_errors']}*" in md
    assert f"*{CAPTIONS['input']}*" in md
    runs = {
        "alg1": [{"f_offtraj_min": 0.518, "f_offtraj_min_t": 31.7, "f_offtraj_final": 0.608}],
        "baseline": [{"f_offtraj_min": 0.9, "f_offtraj_min_t": 99.0, "f_offtraj_final": 0.91}],
    }
    text = " ".join(_drift_lines(runs))
    assert "Algorithm 1 0.518 at 31.7 s → 0.608 at T" in text and "Baseline" not in text
    assert _drift_lines({"baseline": runs["baseline"]}) == []


def test_the_shipped_record_is_found_beside_its_scenario_from_any_working_folder(
    tmp_path, monkeypatch
):
    """A shipped scenario's source is its name in the checkout (scenarios/arm/circular.toml):
    the record is beside the file, not under the working folder."""
    from lbcl_mj import shipped
    from lbcl_mj.scenario import load_scenario

    monkeypatch.chdir(tmp_path)
    shipped_file = shipped.scenarios() / "arm" / "circular.toml"
    for name in ("arm/circular", str(shipped_file)):
        sc = load_scenario(name)
        assert sc.source == "scenarios/arm/circular.toml"
        assert record_path(sc).resolve() == shipped_file.with_suffix(".record.json").resolve()
        assert record_path(sc).is_file()

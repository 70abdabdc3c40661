"""The paper's experiments end to end (Sec. VI, Tables I and II)."""

from __future__ import annotations

import csv
import json

import pytest

from lbcl_mj.report.tables import write_reproduction
from lbcl_mj.studies.paper import DRIFTS, LAWS, TRAJECTORIES, paper_value
from lbcl_mj.studies.reproduce import reproduce


@pytest.fixture(scope="module")
def seed0(tmp_path_factory):
    out = tmp_path_factory.mktemp("paper")
    rep = reproduce([0], workers=2)
    return out, rep, write_reproduction(rep, out)


def test_reproduce_writes_tables_and_figures(seed0):
    out, _, figures = seed0
    for name in ("tables.md", "tables.csv", "tables.json", "runs.json"):
        assert (out / name).stat().st_size > 0
    assert len(figures) == 4 + 4 * 6 and all(p.stat().st_size > 10_000 for p in figures)
    rows = list(csv.DictReader((out / "tables.csv").open()))
    assert len(rows) == 2 * 2 * 3 * 4
    md = (out / "tables.md").read_text()
    assert "Table I" in md and "Table II" in md and "(paper 0.4121)" in md
    assert len(json.loads((out / "runs.json").read_text())) == 12


@pytest.mark.parametrize("metric", ["rms_e", "rms_u"])
def test_tracking_and_effort_within_5_percent_of_the_paper(seed0, metric):
    """RMS‖e‖ and RMS‖τ‖ are set by the gains and the transient: all 12 runs within 5 %."""
    _, rep, _ = seed0
    idx = {(r["trajectory"], r["drift"], r["law"], r["metric"]): r for r in rep.rows}
    for traj in TRAJECTORIES:
        for drift in DRIFTS:
            for law in LAWS:
                ours = idx[traj, drift, law, metric]["ours"].median
                paper = paper_value(traj, drift, law, metric)
                assert abs(ours / paper - 1) <= 0.05, (traj, drift, law, ours, paper)


def test_no_paper_run_diverges_or_saturates(seed0):
    out, _, _ = seed0
    runs = json.loads((out / "runs.json").read_text())
    assert not any(r["diverged"] for r in runs)
    assert all(r["saturated_steps"] == 0 for r in runs)


@pytest.mark.slow
def test_alg1_beats_the_baseline_in_8_of_10_seeds(tmp_path):
    """Over seeds 0–9, Algorithm 1's RMS‖f − f̂‖ < the baseline's in every experiment ≥ 8 times."""
    rep = reproduce(list(range(10)))
    for exp, (n, m) in rep.summary["alg1_beats_baseline_rms_f"].items():
        assert m == 10 and n >= 8, (exp, n)


def test_reproduce_with_set_runs_every_experiment_changed_and_shows_no_printed_values(tmp_path):
    """--set/--duration on reproduce: every run changed, and the tables say the settings are
    not the paper's instead of printing its values beside other numbers."""
    from lbcl_mj.cli import main

    out = tmp_path / "p"
    assert main(["reproduce", "--duration", "4", "--out", str(out), "-q"]) == 0
    runs = json.loads((out / "runs.json").read_text())
    assert len(runs) == 12 and all(r["steps"] == 400 for r in runs)
    md = (out / "tables.md").read_text()
    assert "`sim.duration = 4.0` (`--set`)" in md and "(paper " not in md
    assert "not the paper's settings" in md
    rows = list(csv.DictReader((out / "tables.csv").open()))
    assert rows and all(r["paper"] == "" and r["paper_improvement"] == "" for r in rows)
    assert json.loads((out / "tables.json").read_text())["summary"]["changes"] == {
        "sim.duration": 4.0
    }

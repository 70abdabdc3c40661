"""Rerun recordings: read back with RrdReader; entity paths and row counts; Ctrl-C safety."""

from __future__ import annotations

import collections
import dataclasses
import json
import re

import numpy as np
import pytest
from conftest import REPO
from rerun.chunk import RrdReader

from lbcl_mj.cli import main
from lbcl_mj.phases import Phases
from lbcl_mj.plant import MujocoPlant
from lbcl_mj.report.compare import ROWS, write_comparison
from lbcl_mj.runs import run
from lbcl_mj.scenario import load_scenario
from lbcl_mj.studies.compare import ALIGNED, compare
from lbcl_mj.studies.stats import median

ARM_CIRCULAR = REPO / "scenarios" / "arm" / "circular.toml"


def rows_by_entity(path):
    rows, static = collections.Counter(), set()
    for chunk in RrdReader(path).store().stream().to_chunks():
        if chunk.is_static:
            static.add(str(chunk.entity_path))
        else:
            rows[str(chunk.entity_path)] += chunk.num_rows
    return rows, static


def short(tmp_path, duration: float):
    sc_text = ARM_CIRCULAR.read_text().replace("duration = 100.0", f"duration = {duration}")
    sc_text = sc_text.replace("../../models/", (REPO / "models").as_posix() + "/")
    path = tmp_path / "arm_short.toml"
    path.write_text(sc_text)
    return path


def test_run_recording_has_every_signal_with_one_row_per_step(tmp_path):
    rrd = tmp_path / "run.rrd"
    assert (
        main(["run", str(short(tmp_path, 2.0)), "--out", str(tmp_path / "o"), "--rrd", str(rrd)])
        == 0
    )
    rows, static = rows_by_entity(rrd)
    K = 200
    expected = [
        "/alg1/tracking/q/joint1",
        "/reference/q_d/joint2",
        "/alg1/tracking/e/joint1",
        "/alg1/velocity/qd/joint2",
        "/alg1/input/u/joint2",
        "/alg1/input/tau/joint1",
        "/alg1/function/f/joint1",
        "/alg1/function/f_hat/joint2",
        "/alg1/function/error/on_trajectory",
        "/alg1/function/error/off_trajectory",
        "/alg1/learning/theta/norm",
        "/alg1/learning/theta/layer0",
        "/alg1/learning/theta/layer3",
        "/alg1/learning/gamma/log10_eig_min",
        "/alg1/learning/gamma/log10_eig_max",
        "/levels/log10_lambda_e",
        "/levels/log10_gamma_min",
        "/levels/log10_gamma_max",
        "/alg1/observer/delta_tilde/joint1",
        "/alg1/observer/r_tilde/joint2",
        "/alg1/world/upper_arm",
        "/alg1/world/forearm",
    ]
    for entity in expected:
        assert rows[entity] == K, entity
    assert "/alg1/tracking/q_d/joint1" not in rows  # the reference once, not per law
    # 2 s: the stack (from t_Δ = 3 s) never fills — λmin undefined throughout: not recorded
    assert "/alg1/learning/log10_stack_lambda_min" not in rows
    assert "/alg1/learning/stack_rank" not in rows
    assert any(e.startswith("/alg1/world/forearm/geom") for e in static)  # link capsules
    assert RrdReader(rrd).blueprints()  # opens on a layout


def test_measured_and_applied_signals_are_recorded_dotted_beside_the_true_ones(tmp_path):
    from lbcl_mj.report.recording import write_recording
    from lbcl_mj.runs import run

    changes = {
        "sim.duration": 1.0,
        "sensing.position_noise": 1e-3,
        "sensing.velocity_noise": 1e-3,
        "actuation.delay": 1,
    }
    sc = load_scenario(ARM_CIRCULAR, changes)
    series = run(sc, "alg1", 0)[0].series
    plant = MujocoPlant(sc.model_path())
    rrd = tmp_path / "meas.rrd"
    write_recording(rrd, {"alg1": (plant.model, series)})
    rows = rows_by_entity(rrd)[0]
    for entity in ("tracking/q_meas/joint1", "velocity/qd_meas/joint2", "input/tau_applied/joint1"):
        assert rows[f"/alg1/{entity}"] == 100, entity
    assert "/alg1/input/tau_external/joint1" not in rows  # no disturbance: not recorded
    styles = set()
    for chunk in RrdReader(rrd).store().stream().to_chunks():
        if chunk.is_static and str(chunk.entity_path) == "/alg1/tracking/q_meas/joint1":
            styles |= set(chunk.to_record_batch().schema.names)
    assert any("SeriesPoints" in c for c in styles), styles  # dotted: a point series
    exact = run(load_scenario(ARM_CIRCULAR, {"sim.duration": 1.0}), "alg1", 0)[0].series
    write_recording(tmp_path / "exact.rrd", {"alg1": (plant.model, exact)})
    assert not any("q_meas" in e for e in rows_by_entity(tmp_path / "exact.rrd")[0])


def test_compare_writes_report_results_figures_and_recording(tmp_path):
    out = tmp_path / "cmp"
    phases = Phases()
    figures = write_comparison(
        compare(short(tmp_path, 3.0), [0], workers=1, phases=phases, dither_off=True),
        out,
        phases=phases,
    )
    md = (out / "report.md").read_text()
    assert "| RMS ‖f − f̂‖ along the run [rad/s²] |" in md and "relative ‖f − f̂‖ / ‖f‖" in md
    row = {
        line.split(" | ")[0].strip("| "): line.split(" | ")[1:]
        for line in md.splitlines()
        if line.startswith("| ")
    }
    rank = [c.strip(" |") for c in row["max rank of the stack (Lemma 1 (iii): = ρ)"]]
    assert rank[2] == "n/a" and "n/a" not in rank[:2]  # the baseline has no stack
    assert row["max over the run of λmin(Σ Φ′ᵢᵀΦ′ᵢ) (FE: ≥ λ_e)"][2].strip(" |") == "n/a"
    assert "min over the run of e_OT(t) [rad/s²]" in row and "e_OT(T), at the end [rad/s²]" in row
    assert "One seed is noisy" in md and "--seeds 10" in md
    assert "-0.0 %" not in md and not re.search(r"\bnan\b", md, re.IGNORECASE)
    assert "% improvement over baseline" not in md.split("wall time")[1].split("\n")[1]
    assert list(phases.durations) == ["start", "runs", "scores", "figures"]  # recording inside
    assert [p.stem for p in figures] == [
        "tracking_error", "input", "f_vs_fhat", "function_error", "theta_norm", "excitation",
        "band_errors", "where_data",
    ]  # fmt: skip
    from lbcl_mj.report.compare import FIGURES, FILES

    assert tuple(p.stem for p in figures) == FIGURES  # what compare checks before it starts
    assert {p.name for p in out.iterdir() if p.is_file()} <= set(FILES)
    assert "Truth residual" in md and "within the tolerance" in md
    assert "Sensing: exact" in md and "Actuation: ideal" in md
    assert "Oracle θ*" in md and "Finite excitation" in md
    assert "Where f is learned" in md and "Identification in function space" in md
    assert "‖θ̂(T) − θ*‖" not in md  # weight distances are in results.json only
    assert "## Fair comparisons" in md and "aligned with" in md
    data = json.loads((out / "results.json").read_text())
    floors = data["oracle"]["per_law"]["alg1"]
    assert floors["oracle_rms_f"] > 0 and floors["oracle_rms_f_offtraj"] > 0
    assert 0 < floors["theta_distance_aligned"] <= floors["theta_distance"]
    assert len(floors["function_distance"]) == 4 and floors["function_distance_omega"] > 0
    assert data["runs"]["alg1"][0]["f_band0_count"] >= 50
    traj = data["oracle"]["trajectory"]  # θ* from the curve alone: no better off it than θ*
    assert "the best fit to the data along the curve" in md
    assert traj["per_law"]["alg1"]["theta_distance"] > 0
    assert traj["rms_train"] <= data["oracle"]["rms_train"]
    rls = data["oracle"]["rls"]  # the arm: the rigid-body comparator ran, both variants
    assert rls["exact"]["rms_f"] > 0 and rls["observer"]["rms_f"] > 0 and "Rigid-body" in md
    assert set(data["runs"]) == {"alg1", "alg2", "baseline", "rbf_cl", "regressor_cl"}
    assert data["truth_residual_max"] <= 1e-9
    assert set(data["fair"]) == {"dither off (γ3 = 0)"}  # the matched-gain variant is gone
    pair = {"alg1", "baseline"} if median(data["dither_alignment"]) > ALIGNED else set()
    assert set(data["fair"]["dither off (γ3 = 0)"]) == {"rbf_cl", "regressor_cl"} | pair
    assert ("| dither off (γ3 = 0) |" in md) == bool(pair)
    tuning = data["tuning"]  # from the file's [tuned]: no scan on a first comparison
    assert tuning["source"] == "scenario" and "## Each law as published and tuned" in md
    assert "each law tuned (its own Γ(0) scale" in md
    for law in ("alg2", "baseline"):  # each tuned row is the law's run at its tuned Γ(0)
        c = tuning["scale"][law]
        direct = run(load_scenario(short(tmp_path, 3.0), {"gains.Gamma0": c}), law, 0)[0]
        assert data["tuned"][law][0]["rms_f"] == direct.metrics["rms_f"]
        assert data["tuned"][law][0]["f_band0"] == direct.metrics["f_band0"]
    assert (out / "results.csv").read_text().count("\n") == 1 + 5 * len(ROWS)
    assert len(figures) == 8 and all(p.stat().st_size > 10_000 for p in figures)
    rows, _ = rows_by_entity(out / "recording.rrd")
    for law in ("alg1", "alg2", "baseline"):
        assert rows[f"/{law}/function/f/joint1"] == 300


def test_interrupted_run_leaves_a_readable_recording_and_metrics(tmp_path, monkeypatch):
    """Ctrl-C (KeyboardInterrupt) in the 151st plant step: exit 130, metrics and a recording
    of the 151 control steps done (the last one's physics was cut short)."""
    calls = {"n": 0}
    original = MujocoPlant.advance

    def advance(self, substeps, qacc_out, qvel_out=None):
        calls["n"] += 1
        if calls["n"] > 150:
            raise KeyboardInterrupt
        original(self, substeps, qacc_out, qvel_out)

    monkeypatch.setattr(MujocoPlant, "advance", advance)
    out, rrd = tmp_path / "o", tmp_path / "int.rrd"
    assert main(["run", str(short(tmp_path, 5.0)), "--out", str(out), "--rrd", str(rrd)]) == 130
    res = json.loads((out / "results.json").read_text())
    assert res["interrupted"] is True and res["steps"] == 151 and res["diverged"] is False
    assert np.isfinite(res["rms_e"])
    rows, _ = rows_by_entity(rrd)
    assert rows["/alg1/tracking/e/joint1"] == 151


@pytest.mark.parametrize("law", ["alg2", "baseline"])
def test_every_arm_scenario_runs_with_any_law(law):
    for path in sorted((REPO / "scenarios" / "arm").glob("*.toml")):
        sc = load_scenario(path)
        sc = dataclasses.replace(sc, sim=dataclasses.replace(sc.sim, duration=1.0))
        from lbcl_mj.runs import run

        result, _ = run(sc, law, 0)
        assert not result.diverged and result.metrics["truth_residual_max"] <= 1e-9, path.name


def test_the_report_lists_the_parameters_and_drops_rows_of_no_difference(tmp_path):
    from lbcl_mj.report.compare import parameters, table

    sc = load_scenario(ARM_CIRCULAR)
    text = "\n".join(parameters(sc, 28))
    for words in ("α1 = 15", "γ1 = 0.12", "ρ = 28", "t_Δ = 3 s", "X_OT", "100 points"):
        assert words in text, words
    same = {"rms_e": 0.01, "rms_u": 1.0, "rms_tau": 1.0, "rms_f": 0.5}
    runs = {
        "alg1": [dict.fromkeys([k for k, _, _ in ROWS], 1.0) | same | {"rms_f": 0.25}],
        "baseline": [dict.fromkeys([k for k, _, _ in ROWS], 1.0) | same],
    }
    md = table(runs)
    imp_rows = [line for line in md.splitlines() if line.startswith("| % improvement")]
    assert len(imp_rows) == 1 and "50.0 %" in imp_rows[0]  # only RMS ‖f − f̂‖ differs
    assert "No improvement row where every law is within 0.05 %" in md and "RMS ‖u‖" in md


def test_the_blueprint_reads_per_joint_with_an_arm_per_law_and_no_nan_series(tmp_path):
    from lbcl_mj.report.recording import blueprint, levels_of, write_recording
    from lbcl_mj.runs import run

    sc = load_scenario(ARM_CIRCULAR, {"sim.duration": 1.0})
    runs = {law: run(sc, law, 0)[0].series for law in ("alg1", "baseline")}
    runs["alg1"]["stack_lambda_min"] = np.linspace(1e-9, 1e-3, 100)  # as if the stack filled
    model = MujocoPlant(sc.model_path()).model
    rrd = tmp_path / "b.rrd"
    write_recording(rrd, {law: (model, s) for law, s in runs.items()}, levels_of(sc))
    rows = rows_by_entity(rrd)[0]
    assert rows["/alg1/learning/log10_stack_lambda_min"] == 100
    assert not any(e.startswith("/baseline/learning/log10_stack") for e in rows)  # no NaN series
    assert not any(e.startswith("/baseline/learning/stack_rank") for e in rows)
    root = blueprint(["alg1", "baseline"], 2).root_container
    left, views = root.contents
    arms, events = left.contents
    assert [v.name for v in arms.contents] == ["arm (alg1)", "arm (baseline)"]
    assert events.name == "events"
    tabs = {g.name: [v.name for v in g.contents] for g in views.contents}
    assert "joint 2: tracking error e [rad]" in tabs["tracking"]  # e on its own axis
    learning = " ".join(tabs["learning"])
    assert (
        "log10 λmin" in learning and "rank of the stack" in learning and "log10 eig(Γ)" in learning
    )


def _static_colors(path) -> dict[str, int]:
    """Each static SeriesLines' colour (packed RGBA) by entity, read back from the file."""
    out = {}
    for chunk in RrdReader(path).store().stream().to_chunks():
        if not chunk.is_static:
            continue
        batch = chunk.to_record_batch()
        for name in batch.schema.names:
            if name.endswith(":colors"):
                out[str(chunk.entity_path)] = batch.column(name).to_pylist()[0][0]
    return out


def test_a_recording_reads_at_a_glance(tmp_path):
    """Within a view the lines differ: the joints of one law by shade, the laws by hue; q_d
    light on the dark theme; the true f once in the f view; the tracking error's y range
    after the transient; the recording named, its events logged, the arm z-up."""
    from lbcl_mj.report.recording import (
        REFERENCE,
        blueprint,
        event_marks,
        shade,
        write_recording,
    )

    sc = load_scenario(ARM_CIRCULAR, {"sim.duration": 6.0})
    runs = {law: run(sc, law, 0)[0].series for law in ("alg1", "baseline")}
    model = MujocoPlant(sc.model_path()).model
    rrd = tmp_path / "g.rrd"
    events = [(3.0, "+2 kg payload")]
    write_recording(rrd, {law: (model, s) for law, s in runs.items()}, None, "arm, seed 0", events)
    colors = _static_colors(rrd)
    u = [colors[f"/{law}/input/u/joint{j}"] for law in runs for j in (1, 2)]
    assert len(set(u)) == 4  # every line of the u view its own colour
    r, g, b = shade((31, 119, 180), 1, 2)
    assert (r, g, b) != (31, 119, 180) and min(r, g, b) > 31
    packed = colors["/reference/q_d/joint1"]
    assert [(packed >> s) & 255 for s in (24, 16, 8)] == list(REFERENCE)  # light, not black
    rows, static = rows_by_entity(rrd)
    assert rows["/events"] == 1 and "/alg1/world" in static  # the event; the view coordinates
    root = blueprint(list(runs), 2, list(runs.values())).root_container
    views = {v.name: v for tab in root.contents[1].contents for v in tab.contents}
    f_view = next(v for name, v in views.items() if name.startswith("joint 1: f (true"))
    assert sum("function/f/" in str(c) for c in f_view.contents) == 1  # the true f once
    e_view = views["joint 1: tracking error e [rad] (after the transient)"]
    assert e_view is not None
    # the event is a marker in every time view too, on the view's own scale
    levels = {"log10_lambda_e": -6.0, "log10_gamma_min": -3.0}  # as compare passes them
    marks = event_marks(runs["alg1"], events, levels)
    assert rows["/events/marks/zero"] == 1 and rows["/events/marks/q/joint2"] == 1
    i = int(np.searchsorted(runs["alg1"]["t"], 3.0))
    assert marks["q/joint2"][0] == pytest.approx(runs["alg1"]["x_d"][i, 1], abs=1e-3)
    marked = blueprint(list(runs), 2, list(runs.values()), marks).root_container
    for tab in marked.contents[1].contents:
        for view in tab.contents:
            assert any("/events/marks/" in str(c) for c in view.contents), view.name

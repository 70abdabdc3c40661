"""A truth that does not describe the plant is said, not scored: exit 4, truth_valid false,
and check-truth names the state and the reason. The new arms run and score validly."""

from __future__ import annotations

import json
import re

import numpy as np
import pytest
from conftest import REPO, changed
from test_intake import arm_files, edit

from lbcl_mj.cli import main
from lbcl_mj.plant import open_plant
from lbcl_mj.plant.check import diagnose
from lbcl_mj.report.warnings import worse_than_zero
from lbcl_mj.runs import run
from lbcl_mj.scenario import load_scenario
from lbcl_mj.sim import build
from lbcl_mj.sim.setup import F_SCALE_POINTS, offtraj_points

SHOULDER = '<joint name="shoulder" damping="0.02"/>'
LIMITED = edit(SHOULDER, '<joint name="shoulder" damping="0.02" range="-1.0 1.0"/>')
FAST = "qd = [8.0, 0.0]"  # from q = 0.8 rad at 8 rad/s: the shoulder reaches its stop at 1 rad


def test_a_run_that_reaches_a_joint_limit_is_not_a_valid_score(tmp_path, capsys):
    text = (
        (REPO / "scenarios" / "arm" / "circular.toml").read_text().replace("qd = [0.0, 0.0]", FAST)
    )
    out = tmp_path / "o"
    assert main(["run", str(arm_files(tmp_path, LIMITED, scenario=text)), "--out", str(out)]) == 4
    res = json.loads((out / "results.json").read_text())
    assert res["truth_valid"] is False and res["truth_residual_max"] > 1e-3
    printed = capsys.readouterr()
    rule = r"\([0-9.e+-]+ of max\(1, \|q̈\|\), "
    assert re.search(r"truth residual [0-9.e+-]+ rad/s² " + rule + r"> 1e-09\)", printed.out)
    assert "not a valid score" in printed.err and "check-truth" in printed.err


def test_the_run_line_prints_the_residual_of_a_valid_run(tmp_path, capsys):
    assert main(["run", str(arm_files(tmp_path)), "--out", str(tmp_path / "o")]) == 0
    rule = r"\([0-9.e+-]+ of max\(1, \|q̈\|\), ≤ 1e-09\)"
    assert re.search(r"truth residual [0-9.e+-]+ rad/s² " + rule, capsys.readouterr().out)


def test_diagnose_names_the_limit_that_acts(tmp_path):
    model = tmp_path / "arm.xml"
    model.write_text(LIMITED)
    with open_plant("arm", model, physics_dt=1e-3) as arm:
        arm.sim.reset(np.array([1.05, 0.0]), np.array([2.0, 0.0]))  # past the stop, moving on
        tau = np.array([1.0, 0.0])
        arm.sim.apply(tau)
        reasons = diagnose(arm.truth, arm.sim, tau)
    assert "joint 'shoulder' is at its limit" in reasons[0]


def test_check_truth_prints_the_worst_state_and_why_when_it_fails(capsys):
    scene = REPO / "models" / "scene_arm2dof.xml"
    code = main(
        ["check-truth", str(scene), "--states", "10", "--duration", "0.5", "--tol", "1e-30"]
    )
    out = capsys.readouterr().out
    assert code == 4 and "FAILED" in out
    assert re.search(r"worst of random states: q = \[[-0-9., ]+\], q̇ = ", out)
    assert "because every term agrees at this state" in out  # round-off, not a missing force


@pytest.mark.parametrize(
    "path",
    sorted((REPO / "scenarios" / "n_dof").glob("*.toml"))
    + sorted((REPO / "scenarios" / "scaled").glob("*.toml")),
    ids=lambda p: f"{p.parent.name}/{p.stem}",
)
def test_the_new_arms_run_and_score_validly(path):
    sc = changed(load_scenario(path), duration=1.0)
    result, _ = run(sc, "alg1", 0)
    n = len(sc.initial.q)
    assert result.series["f"].shape == (100, n) and result.series["theta"].shape[0] == 100
    assert not result.diverged and result.metrics["truth_valid"]
    assert result.metrics["truth_residual_max"] <= 1e-9


def test_unit_output_scale_is_the_unscaled_run_bit_for_bit():
    sc = load_scenario(REPO / "scenarios" / "arm" / "vertical_circular.toml")
    plain, _ = run(changed(sc, 2.0), "alg1", 1)
    ones, _ = run(
        changed(sc, 2.0, network={"output_scaling": "value", "f_scale": [1.0, 1.0]}), "alg1", 1
    )
    for key in plain.series.keys() - {"step_wall"}:
        assert np.array_equal(plain.series[key], ones.series[key], equal_nan=True), key


def test_model_f_scale_is_the_rms_of_f_over_omega_and_box_maps_omega_to_the_unit_box():
    sc = load_scenario(REPO / "scenarios" / "scaled" / "puma3dof.toml")
    setup = build(sc)
    lo, hi = np.array(sc.metrics.offtraj_low), np.array(sc.metrics.offtraj_high)
    X = np.random.default_rng(sc.metrics.offtraj_seed + 1).uniform(lo, hi, (F_SCALE_POINTS, 6))
    np.testing.assert_array_equal(X, offtraj_points(sc, 6, F_SCALE_POINTS, stream=1))
    f = setup.truth(X)
    np.testing.assert_allclose(setup.net.out_scale, np.sqrt(np.mean(f * f, 0)), rtol=1e-12)
    corners = (np.vstack([lo, hi]) - setup.net.in_center) * setup.net.in_scale
    np.testing.assert_allclose(corners, [[-1.0] * 6, [1.0] * 6], rtol=0, atol=1e-12)
    setup.plant.close()


def test_worse_than_zero_is_said_in_words(tmp_path, capsys):
    assert worse_than_zero("baseline", {"rel_f": 1.2, "rel_f_offtraj": 0.4}) == [
        "baseline's f̂ is worse than f̂ ≡ 0 on the trajectory (relative error 1.2 ≥ 1): it has "
        "not learned f there"
    ]
    text = (REPO / "scenarios" / "arm" / "circular.toml").read_text() + (
        "\n[network]\nwidths = [2, 2, 2]\n"
    )
    text = text.replace("[initial]\n", "[initial]\ntheta_low = -4.0\ntheta_high = 4.0\n")
    assert main(["run", str(arm_files(tmp_path, scenario=text)), "--out", str(tmp_path / "o")]) == 0
    assert "worse than f̂ ≡ 0 on the trajectory" in capsys.readouterr().err

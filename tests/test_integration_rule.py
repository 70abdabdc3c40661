"""The truth rule scales with |q̈|; the integration rule sees what the q̈ residual cannot (the
implicit damping of MuJoCo's Euler step); saturation and tracking failure are said."""

from __future__ import annotations

import json
import shutil

import numpy as np
from conftest import ARM, REPO

from lbcl_mj.cli import main
from lbcl_mj.cli.commands import _flags
from lbcl_mj.scoring.metrics import tracking_metrics, validity_metrics
from lbcl_mj.scoring.truth import integration_gap, truth_scale


def test_the_truth_rule_is_relative_to_the_size_of_qacc():
    qacc = np.array([[4e4, 1.0], [0.1, 0.2]])
    series = {
        "truth_scale": truth_scale(qacc),
        "truth_residual": np.array([2.5e-9, 5e-10]),  # rounding at |q̈| = 4e4; tiny at 0.2
        "integration_gap": np.array([0.0, 0.0]),
    }
    m = validity_metrics(series, 1e-9, 0.01)
    assert m["truth_valid"] and m["truth_residual_rel_max"] == 5e-10
    series["truth_residual"] = np.array([2.5e-9, 2e-9])  # the small step is not scaled up
    assert not validity_metrics(series, 1e-9, 0.01)["truth_valid"]


def test_the_gap_of_an_explicit_step_is_zero_and_of_an_implicit_one_is_not():
    h, qd, qacc = 1e-3, np.array([[0.5]]), np.array([[2.0]])
    assert integration_gap(qd + h * qacc, qd, qacc, h)[0] < 1e-12
    damped = qd + h * qacc / (1 + h * 50.0)  # (M + hD)⁻¹ with M = 1, D = 50
    assert integration_gap(damped, qd, qacc, h)[0] > 0.09


def damped_arm(tmp_path, damping: str) -> str:
    """The shipped arm with its joints' damping raised: a light forearm, a coarse step."""
    for name in ("scene_arm2dof.xml", "arm2dof.xml"):
        shutil.copy(REPO / "models" / name, tmp_path / name)
    arm = tmp_path / "arm2dof.xml"
    text = arm.read_text().replace('damping="0.02"', f'damping="{damping}"')
    arm.write_text(text.replace('damping="0.015"', f'damping="{damping}"'))
    return str(tmp_path / "scene_arm2dof.xml")


def test_a_heavily_damped_arm_breaks_the_integration_rule_and_says_why(tmp_path, capsys):
    model = damped_arm(tmp_path, "3")
    base = ["run", str(ARM / "circular.toml"), "--set", f"plant.model={json.dumps(model)}"]
    base += ["--duration", "1"]
    assert main([*base, "--out", str(tmp_path / "a")]) == 4
    err = capsys.readouterr().err
    assert "integration gap" in err and "damping·dt / λmin(M)" in err and "RK4" in err
    data = json.loads((tmp_path / "a" / "results.json").read_text())
    assert data["truth_valid"] and not data["integration_valid"]  # q̈ alone looks fine
    assert main([*base, "--allow-integration-gap", "--out", str(tmp_path / "b")]) == 0
    rk4 = [*base, "--set", "sim.integrator=RK4", "--out", str(tmp_path / "c")]
    assert main(rk4) == 0
    data = json.loads((tmp_path / "c" / "results.json").read_text())
    assert data["integration_valid"] and data["integration_rule"] == "not tested (RK4)"
    eulerdamp_off = [*base, "--set", "sim.integrator=Euler", "--out", str(tmp_path / "d")]
    arm = tmp_path / "arm2dof.xml"
    arm.write_text(
        arm.read_text().replace(
            '<compiler angle="radian" autolimits="true"/>',
            '<compiler angle="radian" autolimits="true"/><option><flag eulerdamp="disable"/>'
            "</option>",
        )
    )
    assert main(eulerdamp_off) == 0  # an explicit step: the gap is rounding
    assert json.loads((tmp_path / "d" / "results.json").read_text())["integration_gap_max"] < 1e-6


def test_saturation_and_tracking_failure_are_said_in_one_line_each():
    t = np.arange(100) * 0.01
    x_d = np.stack([0.3 * np.sin(t), 0.3 * np.cos(t)], axis=1)
    m = tracking_metrics({"x_d": x_d, "e": 2.0 * np.ones((100, 2))}, np.zeros(2))
    assert m["tracking_failed"] and m["tracking_ratio"] > 5
    ok = tracking_metrics({"x_d": x_d, "e": 0.01 * np.ones((100, 2))}, np.zeros(2))
    assert not ok["tracking_failed"]
    flags = _flags({**m, "rms_e": 2.8, "saturated_steps": 40, "steps": 100, "saturated_share": 0.4})
    assert len(flags) == 2 and "40 of 100 control steps (40.0 %)" in flags[0]
    assert flags[1].startswith("tracking failed")


def _one_link(integrator: str, damping: float, timestep: float = 0.002):
    import mujoco

    xml = (
        f'<mujoco><option timestep="{timestep}" integrator="{integrator}"/><worldbody>'
        f'<body><joint name="j" axis="0 1 0" damping="{damping}"/>'
        '<geom type="capsule" fromto="0 0 0 0.2 0 0" size="0.01" mass="0.1"/></body>'
        '</worldbody><actuator><motor joint="j"/></actuator></mujoco>'
    )
    return mujoco.MjModel.from_xml_string(xml)


def test_the_advice_fits_the_integrator_and_never_makes_the_run_diverge():
    from lbcl_mj.plant.integration import RK4_LIMIT, damping_ratio, gap_cause

    stiff = _one_link("implicitfast", damping=5.0)  # a light link, heavily damped
    ratio = damping_ratio(stiff, np.zeros(1))
    assert ratio > RK4_LIMIT  # RK4 at this step would diverge
    words = gap_cause(stiff, np.zeros(1))
    assert "implicitfast" in words and "eulerdamp" not in words  # no advice that does nothing
    rk4_dt = float(words.split("sim.physics_dt ≤ ")[1].split(" s")[0])
    assert rk4_dt * ratio / stiff.opt.timestep < RK4_LIMIT  # the step it names is stable
    stiff_euler = _one_link("Euler", damping=5.0)
    assert "eulerdamp=" not in gap_cause(stiff_euler, np.zeros(1))  # explicit: would diverge
    mild = _one_link("Euler", damping=0.001)
    assert damping_ratio(mild, np.zeros(1)) < 1
    assert 'eulerdamp="disable"' in gap_cause(mild, np.zeros(1))
    assert 'sim.integrator = "RK4" at this step' in gap_cause(mild, np.zeros(1))


def test_a_divergence_at_the_start_says_the_physics_step_is_unstable(tmp_path, capsys):
    from lbcl_mj.plant.integration import damping_ratio

    def xml(damping: float) -> str:
        link = (
            '<body name="{b}" pos="{p}"><joint name="{j}" axis="0 0 1" damping="{d}"/>'
            '<geom type="capsule" fromto="0 0 0 0.2 0 0" size="0.01" mass="0.1"/>{inner}</body>'
        )
        inner = link.format(b="b2", p="0.2 0 0", j="j2", d=damping, inner="")
        arm = link.format(b="b1", p="0 0 0", j="j1", d=damping, inner=inner)
        motors = '<motor joint="j1"/><motor joint="j2"/>'
        return (
            '<mujoco><option timestep="0.002" integrator="RK4" gravity="0 0 0"/>'
            f"<worldbody>{arm}</worldbody><actuator>{motors}</actuator></mujoco>"
        )

    unit = damping_ratio(__import__("mujoco").MjModel.from_xml_string(xml(1.0)), np.zeros(2))
    model = tmp_path / "stiff_rk4.xml"
    model.write_text(xml(8.0 / unit))  # damping·dt/λmin(M) = 8 at q = 0: RK4 unstable
    args = ["run", str(ARM / "circular.toml"), "--set", f"plant.model={json.dumps(str(model))}"]
    args += ["--set", "sim.integrator=RK4", "--set", "sim.physics_dt=0.002", "--duration", "2"]
    assert main([*args, "--out", str(tmp_path / "o")]) == 3  # diverged
    err = capsys.readouterr().err
    assert "the physics step is unstable for this arm" in err and "sim.physics_dt ≤" in err

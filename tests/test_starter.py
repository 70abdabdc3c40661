"""``adapt --scenario``: a starter scenario that runs at once — a sine per joint around the
file's home pose inside the ranges, and a physics chosen by probing the ladder (a stiff
implicitfast arm gets RK4 at a finer step, with why the others failed), or a refusal that names
the closest candidate and writes nothing."""

from __future__ import annotations

import re

import mujoco
import numpy as np
import pytest
from conftest import REPO

from lbcl_mj.cli import main
from lbcl_mj.errors import ConfigError
from lbcl_mj.plant.adapt import adapt
from lbcl_mj.plant.integration import RK4_LIMIT, damping_ratio
from lbcl_mj.runs import run
from lbcl_mj.scenario import load_scenario
from lbcl_mj.studies.starter import starter

SERVO = REPO / "tests" / "data" / "published" / "servo_arm.xml"


def test_the_starter_runs_around_the_home_pose_at_the_files_own_physics(tmp_path, capsys):
    model, scenario = tmp_path / "out" / "servo.xml", tmp_path / "out" / "servo.toml"
    assert main(["adapt", str(SERVO), "-o", str(model), "--scenario", str(scenario)]) == 0
    assert "run it: lbcl-mj run" in capsys.readouterr().out
    sc = load_scenario(scenario)
    assert list(sc.reference.offset) == [0.5, 0.2]  # the file's "home" keyframe, inside the ranges
    assert sc.sim.integrator == "Euler" and sc.sim.physics_dt == 0.002  # the file's own
    assert sc.network.input_scaling == "box" and sc.network.output_scaling == "model"
    result, _ = run(load_scenario(scenario, {"sim.duration": 2.0}))
    m = result.metrics
    assert not result.diverged and m["truth_valid"] and m["integration_valid"]
    assert m["rms_e"] < 0.05  # [rad] it tracks its own reference


def _stiff(tmp_path, ratio: float, ctrl: float = 5.0):
    """Two light links under implicitfast at 2 ms, their damping set so that damping·dt /
    λmin(M) = ``ratio`` at q = 0 — RK4 at that step diverges above 2.78."""

    def xml(damping: float) -> str:
        link = (
            '<body name="{b}" pos="{p}"><joint name="{j}" axis="0 1 0" range="-2 2" '
            f'damping="{damping}"/><geom type="capsule" fromto="0 0 0 0.2 0 0" size="0.01" '
            'mass="0.1"/>{inner}</body>'
        )
        inner = link.format(b="b2", p="0.2 0 0", j="j2", inner="")
        arm = link.format(b="b1", p="0 0 0", j="j1", inner=inner)
        motors = "".join(
            f'<motor joint="{j}" ctrlrange="-{ctrl} {ctrl}" ctrllimited="true"/>'
            for j in ("j1", "j2")
        )
        return (
            '<mujoco><compiler angle="radian"/><option timestep="0.002" '
            f'integrator="implicitfast" gravity="0 0 0"/><worldbody>{arm}</worldbody>'
            f"<actuator>{motors}</actuator></mujoco>"
        )

    unit = mujoco.MjModel.from_xml_string(xml(1.0))
    damping = ratio / damping_ratio(unit, np.zeros(2))
    path = tmp_path / "stiff.xml"
    path.write_text(xml(damping))
    return path


def test_a_stiff_implicitfast_arm_gets_rk4_at_a_finer_step_and_says_why(tmp_path):
    original = _stiff(tmp_path, ratio=4.0)  # RK4 stable from 2 ms · 2.78 / 4 ≈ 1.4 ms down
    adapted = tmp_path / "stiff_adapted.xml"
    adapted.write_text(adapt(original, out_dir=tmp_path).xml)
    made = starter(original, adapted, tmp_path / "stiff.toml")
    assert (made.chosen.integrator, made.chosen.physics_dt) == ("RK4", 1e-3)
    assert made.chosen.physics_dt * 4.0 / 0.002 < RK4_LIMIT
    failed = {t.words: "; ".join(t.problems) for t in made.tried[:-1]}
    assert "the integration rule fails" in failed["the file's own integrator and step"]
    assert "the integration rule fails" in failed["Euler at 1 ms"]
    unstable = failed["RK4 at the file's step"]  # RK4 beyond its limit: no bounded run
    assert "diverged" in unstable or "at the motors' limits" in unstable
    text = made.path.read_text()
    assert f"tried first: RK4 at the file's step: {unstable}" in text  # said in the file
    sc = load_scenario(made.path)
    assert sc.sim.integrator == "RK4" and sc.sim.physics_dt == 1e-3


def test_no_physics_passing_is_refused_naming_the_closest_and_writes_nothing(tmp_path):
    original = _stiff(tmp_path, ratio=0.1, ctrl=1e-4)  # motors too weak to follow anything
    adapted = tmp_path / "weak_adapted.xml"
    adapted.write_text(adapt(original, out_dir=tmp_path).xml)
    out = tmp_path / "weak.toml"
    with pytest.raises(ConfigError, match="no physics on the ladder passed its probe; the closest"):
        starter(original, adapted, out)
    assert not out.exists() and not list(tmp_path.glob(".weak.probe.*"))


def test_an_arm_too_stiff_for_every_step_on_the_ladder_is_refused_saying_the_step_it_needs(
    tmp_path,
):
    original = _stiff(tmp_path, ratio=300.0)  # RK4 needs 2 ms · 2.78 / 300 ≈ 19 µs
    adapted = tmp_path / "stiff_adapted.xml"
    adapted.write_text(adapt(original, out_dir=tmp_path).xml)
    with pytest.raises(ConfigError) as err:
        starter(original, adapted, tmp_path / "stiff.toml")
    text = str(err.value)
    ratio = float(
        re.search(r"the arm is stiff: damping·dt / λmin\(M\) = (\S+) at the start", text)[1]
    )
    assert 250 < ratio < 350  # at the reference's start, not q = 0
    need = float(text.split("sim.physics_dt ≤ ")[1].split(" s")[0])
    assert need == pytest.approx(0.8 * RK4_LIMIT * 0.002 / ratio, rel=0.05)  # 2 digits


LIGHT = (  # a wrist so light that its dry friction is far beyond a 100 Hz controller
    '<mujoco><compiler angle="radian"/><option timestep="0.002" integrator="RK4" '
    'gravity="0 0 0"/><worldbody><body name="b1"><joint name="j1" axis="0 1 0" range="-2 2"/>'
    '<geom type="capsule" fromto="0 0 0 0.3 0 0" size="0.03" mass="1"/><body name="b2" '
    'pos="0.3 0 0"><joint name="j2" axis="1 0 0" range="-6 6" frictionloss="1"/><geom '
    'type="capsule" fromto="0 0 0 0.05 0 0" size="0.005" mass="0.01"/></body></body>'
    '</worldbody><actuator><motor joint="j1" ctrlrange="-50 50" ctrllimited="true"/>'
    '<motor joint="j2" ctrlrange="-50 50" ctrllimited="true"/></actuator></mujoco>'
)


def test_a_physics_whose_tracking_fails_is_not_written_and_the_refusal_names_the_joint(
    tmp_path,
):
    original = tmp_path / "light.xml"
    original.write_text(LIGHT)
    adapted = tmp_path / "light_adapted.xml"
    adapted.write_text(adapt(original, out_dir=tmp_path).xml)
    out = tmp_path / "light.toml"
    with pytest.raises(ConfigError, match=r"no tracking .*worst joint 'j2'.*\|f\| reaches"):
        starter(original, adapted, out)
    assert not out.exists()

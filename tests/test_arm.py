"""The MuJoCo arm against its Pinocchio ground truth."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import mujoco
import numpy as np
import pinocchio as pin
import pytest
from conftest import REPO

from lbcl_mj import ModelError
from lbcl_mj.cli import main
from lbcl_mj.plant import ArmTruth, MujocoPlant, load_model, pinocchio_model, read_friction
from lbcl_mj.plant.check import check_random_states
from lbcl_mj.plant.input_map import input_map
from lbcl_mj.runs import run
from lbcl_mj.scenario import load_scenario
from lbcl_mj.studies.check_truth import check_along_run

MODELS = sorted((REPO / "models").glob("*.xml"))
ARM = REPO / "models" / "arm2dof.xml"
ARM_SCENES = [
    REPO / "models" / f"scene_{name}.xml"
    for name in ("arm2dof", "arm2dof_vertical", "linear_axis", "puma3dof", "panda7dof")
]


@pytest.mark.parametrize("path", MODELS, ids=lambda p: p.name)
def test_pinocchio_model_has_mujocos_masses_and_centre_of_mass(path):
    """Each joint carries its body and the jointless bodies welded below it, and the moving
    bodies' centre of mass is where MuJoCo puts it at random q (kinematics read alike)."""
    mj = load_model(path)
    pm = pinocchio_model(path, mj)
    pd, d = pm.createData(), mujoco.MjData(mj)
    assert pm.nv == mj.nv
    for j in range(1, pm.njoints):
        body = mj.jnt_bodyid[j - 1]
        assert pm.inertias[j].mass == pytest.approx(mj.body_mass[mj.body_weldid == body].sum())
    moving = mj.body_weldid != 0
    for q in np.random.default_rng(0).uniform(-1, 1, (5, mj.nq)):
        d.qpos[:] = q
        mujoco.mj_kinematics(mj, d)
        com = (mj.body_mass[moving, None] * d.xipos[moving]).sum(0) / mj.body_mass[moving].sum()
        np.testing.assert_allclose(pin.centerOfMass(pm, pd, q), com, rtol=0, atol=1e-12)
    np.testing.assert_allclose(pm.armature, mj.dof_armature, rtol=0, atol=1e-15)
    np.testing.assert_allclose(pm.damping, mj.dof_damping, rtol=0, atol=1e-15)
    np.testing.assert_array_equal(pm.gravity.linear, mj.opt.gravity)  # the parser ignores it


@pytest.mark.parametrize("path", ARM_SCENES, ids=lambda p: p.name)
def test_truth_residual_is_below_1e_9(path):
    """Pinocchio's f + u equals MuJoCo's q̈ (qacc after mj_forward), random states and a run."""
    assert check_random_states(path, n_states=100).residual <= 1e-9
    check, gap = check_along_run(path, duration=2.0)
    assert check.relative <= 1e-9 and check.residual <= 1e-9
    assert gap.relative <= gap.tolerance  # the shipped arms keep the integration rule


def test_check_truth_command(capsys):
    assert main(["check-truth", str(ARM_SCENES[0]), "--states", "20", "--duration", "1"]) == 0
    assert "OK" in capsys.readouterr().out


def test_truth_is_minus_minv_of_coriolis_gravity_and_friction():
    """f = −M⁻¹(C q̇ + g + D q̇ + τ_c): rebuild it from MuJoCo's own terms at a few states."""
    truth = ArmTruth(ARM_SCENES[1])  # with gravity in the plane
    m = truth.mj_model
    d = mujoco.MjData(m)
    rng = np.random.default_rng(0)
    M = np.zeros((2, 2))
    for _ in range(10):
        q, qd = rng.uniform(-2, 2, 2), rng.uniform(-2, 2, 2)
        d.qpos[:], d.qvel[:] = q, qd
        mujoco.mj_forward(m, d)
        mujoco.mj_fullM(m, d, M)
        bias = d.qfrc_bias - d.qfrc_passive  # C q̇ + g, plus the damping D q̇
        expected = -np.linalg.solve(M, bias + truth.friction.torque(qd))
        np.testing.assert_allclose(truth.f_one(q, qd), expected, rtol=1e-10, atol=1e-12)


def test_input_map_makes_qdd_equal_f_plus_u():
    truth = ArmTruth(ARM_SCENES[0])
    plant = MujocoPlant(ARM_SCENES[0], 1e-3, truth.force, "mass_matrix")
    plant.reset(np.array([0.3, -0.4]), np.array([0.5, 0.2]))
    u = np.array([1.5, -2.0])
    M = plant.mass_matrix()
    tau, u_applied, saturated = input_map(M, u, plant.tau_min, plant.tau_max)
    assert not saturated and np.array_equal(u_applied, u)
    np.testing.assert_allclose(tau, M @ u, rtol=1e-14)
    f = truth.f_one(np.array([0.3, -0.4]), np.array([0.5, 0.2]))
    np.testing.assert_allclose(plant.qacc(tau), f + u, atol=1e-12)


def test_saturated_torque_is_clipped_and_u_reconstructed():
    truth = ArmTruth(ARM_SCENES[0])
    plant = MujocoPlant(ARM_SCENES[0], 1e-3, truth.force, "mass_matrix")
    plant.reset(np.zeros(2), np.zeros(2))
    M = plant.mass_matrix()
    u_cmd = np.linalg.solve(
        M, [40.0, 5.0]
    )  # asks 40 N m of the shoulder (limit 25), 5 of the elbow
    tau, u, saturated = input_map(M, u_cmd, plant.tau_min, plant.tau_max)
    assert saturated and plant.tau_max[0] == 25.0
    np.testing.assert_allclose(tau, [25.0, 5.0], rtol=0, atol=1e-12)  # only the shoulder clips
    np.testing.assert_allclose(M @ u, tau, atol=1e-12)  # u is what the clipped τ really gives


def test_arm_f_is_of_the_order_of_the_papers():
    """RMS‖f‖ on the circular reference (f̂ ≡ 0's score) is between 0.5 and 2 rad/s²."""
    sc = load_scenario(REPO / "scenarios" / "arm" / "circular.toml")
    sc = dataclasses.replace(sc, sim=dataclasses.replace(sc.sim, duration=8.0))
    result, _ = run(sc, "baseline", 0)
    assert 0.5 < result.metrics["rms_f_reference"] < 2.0
    assert result.metrics["truth_residual_max"] <= 1e-9 and not result.diverged


def _edited(tmp_path: Path, old: str, new: str) -> Path:
    xml = ARM.read_text()
    assert old in xml
    path = tmp_path / "arm_edited.xml"
    path.write_text(xml.replace(old, new))
    return path


def test_missing_friction_parameter_is_named(tmp_path):
    bad = _edited(tmp_path, '<numeric name="coulomb_velocity" data="0.05"/>', "")
    with pytest.raises(ModelError, match="coulomb_velocity"):
        read_friction(load_model(bad), bad)
    bad = _edited(tmp_path, 'data="0.03 0.02"', 'data="0.03"')
    with pytest.raises(ModelError, match=r"coulomb_friction.*2 values"):
        ArmTruth(bad)


def test_missing_actuator_or_joint_is_named(tmp_path):
    bad = _edited(tmp_path, '<motor name="elbow" joint="elbow" gear="1" ctrlrange="-12 12"/>', "")
    with pytest.raises(ModelError, match="joint 'elbow' has no actuator"):
        MujocoPlant(bad, 1e-3)
    bad = _edited(
        tmp_path,
        '<motor name="elbow" joint="elbow" gear="1"',
        '<motor name="elbow" joint="shoulder" gear="1"',
    )
    with pytest.raises(ModelError, match="joint 'shoulder' has two motors"):
        MujocoPlant(bad, 1e-3)

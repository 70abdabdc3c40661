"""Every MJCF compiles and steps cleanly; the paper plant is exactly ẍ = f(x, ẋ) + u."""

from __future__ import annotations

from pathlib import Path

import mujoco
import numpy as np
import pytest

from lbcl_mj import ModelError
from lbcl_mj.plant import MujocoPlant, PaperDrift, inspect_arm, load_model

MODELS = sorted((Path(__file__).resolve().parents[1] / "models").glob("*.xml"))
PAPER_PLANT = next(p for p in MODELS if p.name == "paper_plant.xml")
WARNINGS = [w for w in mujoco.mjtWarning.__members__ if w != "mjNWARNING"]


@pytest.mark.parametrize("path", MODELS, ids=lambda p: p.name)
def test_model_compiles_and_steps_one_second_without_warnings(path):
    model = load_model(path)
    data = mujoco.MjData(model)
    if model.nkey:
        mujoco.mj_resetDataKeyframe(model, data, 0)
    rng = np.random.default_rng(0)  # deterministic control noise
    lo, hi = model.actuator_ctrlrange.T
    for _ in range(round(1.0 / model.opt.timestep)):
        data.ctrl[:] = rng.uniform(0.05 * lo, 0.05 * hi)
        mujoco.mj_step(model, data)
    raised = {w: data.warning[getattr(mujoco.mjtWarning, w)].number for w in WARNINGS}
    assert not any(raised.values()), raised
    assert np.all(np.isfinite(data.qpos)) and np.all(np.isfinite(data.qvel))


def test_paper_plant_has_home_keyframe_at_the_papers_x0():
    model = load_model(PAPER_PLANT)
    key = model.key("home")
    np.testing.assert_array_equal(key.qpos, [1.0472, -0.5236])


def test_paper_plant_mass_matrix_is_identity_everywhere():
    plant = MujocoPlant(PAPER_PLANT, 1e-3)
    rng = np.random.default_rng(1)
    M = np.zeros((2, 2))
    for _ in range(20):
        plant.reset(rng.uniform(-np.pi, np.pi, 2), rng.uniform(-3, 3, 2))
        mujoco.mj_fullM(plant.model, plant.data, M)
        np.testing.assert_allclose(M, np.eye(2), rtol=0, atol=1e-15)
    assert np.array_equal(plant.model.opt.gravity, np.zeros(3))


@pytest.mark.parametrize("drift", ["f1", "f2"])
def test_mujoco_qacc_equals_f_plus_u(drift):
    f = PaperDrift(drift)
    plant = MujocoPlant(PAPER_PLANT, 1e-3, f.force)
    m, d = plant.model, plant.data
    rng = np.random.default_rng(2)
    for _ in range(50):
        q, qd, u = rng.uniform(-2, 2, 2), rng.uniform(-2, 2, 2), rng.uniform(-50, 50, 2)
        plant.reset(q, qd)
        d.ctrl[:] = u
        d.qfrc_applied[:] = f.force(d.qpos, d.qvel)
        mujoco.mj_forward(m, d)
        np.testing.assert_allclose(d.qacc, f(np.r_[q, qd][None])[0] + u, rtol=0, atol=1e-12)


def test_one_physics_step_follows_f_plus_u():
    """Semi-implicit Euler at 1 ms: q̇⁺ = q̇ + h (f + u), with f from the step's start state."""
    f = PaperDrift("f1")
    plant = MujocoPlant(PAPER_PLANT, 1e-3, f.force)
    q, qd, u = np.array([0.4, -0.3]), np.array([0.2, 0.5]), np.array([3.0, -1.0])
    plant.reset(q, qd)
    plant.step(u, 1)
    expected = qd + 1e-3 * (f(np.r_[q, qd][None])[0] + u)
    np.testing.assert_allclose(plant.state()[1], expected, rtol=0, atol=1e-13)


def test_paper_drifts_scalar_and_batched_agree():
    X = np.random.default_rng(3).uniform(-3, 3, (10, 4))
    for name in ("f1", "f2"):
        f = PaperDrift(name)
        batched = f(X)
        for i in range(len(X)):
            np.testing.assert_allclose(f.force(X[i, :2], X[i, 2:]), batched[i], rtol=0, atol=1e-14)


def test_model_without_matching_actuators_is_refused(tmp_path):
    xml = PAPER_PLANT.read_text().replace(
        '<motor name="motor2" joint="joint2" class="paper_plant"/>', ""
    )
    bad = tmp_path / "one_motor.xml"
    bad.write_text(xml)
    with pytest.raises(ModelError, match="joint 'joint2' has no actuator"):
        inspect_arm(load_model(bad), bad)


def test_missing_model_file_is_a_clear_error(tmp_path):
    with pytest.raises(ModelError, match="not found"):
        load_model(tmp_path / "nope.xml")

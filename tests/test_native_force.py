"""The native passive-force callback equals the Python qfrc_applied path, and is per-MjData."""

from __future__ import annotations

import ctypes
from pathlib import Path

import mujoco
import numpy as np
import pytest

from lbcl_mj.errors import NativeCallbackError
from lbcl_mj.plant import ArmTruth, MujocoPlant, PaperDrift, native_force

MODELS = Path(__file__).resolve().parents[1] / "models"
PAPER = MODELS / "paper_plant.xml"
ARM = MODELS / "scene_arm2dof.xml"


def _trajectory(plant: MujocoPlant, steps: int, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    plant.reset(np.array([0.4, -0.3]), np.array([0.2, 0.5]))
    out = []
    for _ in range(steps):
        plant.step(rng.uniform(-2.0, 2.0, plant.n), 10)
        out.append(np.concatenate(plant.state()))
    return np.array(out)


@pytest.mark.parametrize("drift", ["f1", "f2"])
def test_paper_drift_in_callback_matches_python_path(drift):
    """Same formulas; libm and numpy's tanh may differ in the last bit, hence 1e-12."""
    f = PaperDrift(drift)
    fast = MujocoPlant(PAPER, 1e-3, f.force, native=f.native)
    slow = MujocoPlant(PAPER, 1e-3, f.force)
    assert fast.native and not slow.native
    a, b = _trajectory(fast, 300, 0), _trajectory(slow, 300, 0)
    np.testing.assert_allclose(a, b, rtol=0, atol=1e-12)
    assert np.max(np.abs(a[:, 2:] - a[0, 2:])) > 0.1  # the drift really acted


def test_arm_friction_in_callback_matches_python_path():
    truth = ArmTruth(ARM)
    fast = MujocoPlant(ARM, 1e-3, truth.force, "mass_matrix", truth.native)
    slow = MujocoPlant(ARM, 1e-3, truth.force, "mass_matrix")
    a, b = _trajectory(fast, 300, 1), _trajectory(slow, 300, 1)
    np.testing.assert_allclose(a, b, rtol=0, atol=1e-12)
    assert np.max(np.abs(a[:, 2:])) > 0.1  # the arm really moved, so friction acted


def test_qacc_under_callback_is_f_plus_u():
    f = PaperDrift("f2")
    plant = MujocoPlant(PAPER, 1e-3, f.force, native=f.native)
    rng = np.random.default_rng(2)
    for _ in range(20):
        q, qd, u = rng.uniform(-2, 2, 2), rng.uniform(-2, 2, 2), rng.uniform(-50, 50, 2)
        plant.reset(q, qd)
        np.testing.assert_allclose(plant.qacc(u), f(np.r_[q, qd][None])[0] + u, rtol=0, atol=1e-12)


def test_unregistered_data_gets_no_force_and_release_frees_the_slot():
    f = PaperDrift("f1")
    plant = MujocoPlant(PAPER, 1e-3, f.force, native=f.native)
    bare = MujocoPlant(PAPER, 1e-3)  # no force: must stay a free double integrator
    q, qd = np.array([0.4, -0.3]), np.array([0.2, 0.5])
    bare.reset(q, qd)
    bare.step(np.zeros(2), 10)
    np.testing.assert_allclose(bare.state()[1], qd, rtol=0, atol=1e-15)
    slot = plant._native.slot
    plant.close()
    assert native_force._TABLE[slot, 0] == 0 and not plant.native
    reg = native_force.register(bare.model, bare.data, f.native)  # now bare gets the drift
    bare.reset(q, qd)
    bare.step(np.zeros(2), 1)
    np.testing.assert_allclose(bare.state()[1], qd + 1e-3 * f(np.r_[q, qd][None])[0], atol=1e-15)
    reg.release()


def test_bad_native_force_is_refused():
    plant = MujocoPlant(ARM, 1e-3)
    with pytest.raises(ValueError, match="kind"):
        native_force.register(plant.model, plant.data, native_force.NativeForce("gravity"))


def test_runs_release_their_slot():
    """A long sweep in one process must not exhaust the registry (64 slots)."""
    from conftest import paper_scenario

    from lbcl_mj.runs import run

    before = int(np.count_nonzero(native_force._TABLE[:, 0]))
    for seed in range(native_force.SLOTS + 2):
        run(paper_scenario("f1_circular", duration=0.05), "alg1", seed)
    assert int(np.count_nonzero(native_force._TABLE[:, 0])) == before


def test_a_passive_callback_set_by_someone_else_is_refused_not_skipped():
    MujocoPlant(PAPER, 1e-3, PaperDrift("f1").force, native=PaperDrift("f1").native).close()
    ours = mujoco.get_mjcb_passive()
    foreign = ctypes.CFUNCTYPE(None, ctypes.c_void_p, ctypes.c_void_p)(lambda m, d: None)
    mujoco.set_mjcb_passive(None)
    mujoco.set_mjcb_passive(foreign)
    try:
        f = PaperDrift("f1")
        with pytest.raises(NativeCallbackError, match="already set"):
            MujocoPlant(PAPER, 1e-3, f.force, native=f.native)
        assert mujoco.get_mjcb_passive() is foreign  # left as the user set it
    finally:
        mujoco.set_mjcb_passive(None)
        mujoco.set_mjcb_passive(ours)


def test_self_check_fails_loudly_when_the_callback_and_mujoco_disagree(monkeypatch):
    """A callback computing twice the friction it is given must not pass the self-check."""
    real = native_force._claim

    def doubled(model, data, force):
        if force.kind == "coulomb":
            v_s, *F_c = force.params
            force = native_force.NativeForce("coulomb", (v_s, *(2.0 * f for f in F_c)))
        return real(model, data, force)

    native_force._self_check()  # the real callback passes
    monkeypatch.setattr(native_force, "_claim", doubled)
    with pytest.raises(NativeCallbackError, match="self-check failed"):
        native_force._self_check()

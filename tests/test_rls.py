"""RLS rigid-body comparator: fed exact accelerations, it predicts the arm's f off the data."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from conftest import REPO

from lbcl_mj.identify.rls import (
    DIVERGED_FACTOR,
    FORGET,
    predict_f,
    predict_grid,
    predict_many,
    regressor,
    regressors,
    rls_init,
    rls_steps,
    rls_update,
    true_parameters,
)
from lbcl_mj.plant import ArmTruth, MujocoPlant

SCENES = [REPO / "models" / "scene_arm2dof.xml", REPO / "models" / "scene_arm2dof_vertical.xml"]


def test_regressor_with_the_model_parameters_is_the_motor_torque():
    truth = ArmTruth(SCENES[1])
    p = true_parameters(truth)
    rng = np.random.default_rng(0)
    for _ in range(10):
        q, v, a = rng.uniform(-2, 2, (3, 2))
        tau = pin.rnea(truth.model, truth.data, q, v, a) + truth.passive_torque(q, v)
        np.testing.assert_allclose(regressor(truth, q, v, a) @ p, tau, rtol=0, atol=1e-12)
    X = rng.uniform(-1, 1, (5, 4))
    for x in X:
        np.testing.assert_allclose(
            predict_f(truth, p, x[:2], x[2:]), truth(x[None])[0], rtol=0, atol=1e-10
        )


@pytest.mark.parametrize("scene", SCENES, ids=lambda p: p.stem)
def test_rls_on_an_exciting_trajectory_predicts_f_on_held_out_states(scene):
    """MuJoCo drives the arm with a multisine torque; RLS gets (q, q̇, exact q̈, τ)."""
    truth = ArmTruth(scene)
    plant = MujocoPlant(scene, 1e-3, truth.force, "mass_matrix", truth.native)
    plant.reset(np.zeros(2), np.zeros(2))
    st = rls_init(regressor(truth, np.zeros(2), np.zeros(2), np.zeros(2)).shape[1])
    w = np.array([[0.7, 1.9, 3.1], [1.3, 2.3, 4.7]])  # [rad/s]
    amp = np.array([4.0, 1.5]) * (1.0 + 4.0 * (scene == SCENES[1]))  # [N m]
    for k in range(3000):  # 30 s at 100 Hz
        t = 0.01 * k
        tau = amp * np.sin(w * t).sum(axis=1) / 3.0
        q, v = plant.state()
        acc = truth(np.r_[q, v][None])[0] + np.linalg.solve(plant.mass_matrix(), tau)  # exact
        st = rls_update(st, regressor(truth, q, v, acc), tau)
        plant.step(tau, 10)
    rng = np.random.default_rng(1)
    X = np.column_stack([rng.uniform(-np.pi, np.pi, (200, 2)), rng.uniform(-2, 2, (200, 2))])
    f = truth(X)
    pred = np.array([predict_f(truth, st.p, x[:2], x[2:]) for x in X])
    rel = np.linalg.norm(pred - f, axis=1).max() / np.linalg.norm(f, axis=1).max()
    assert rel <= 1e-6, rel


@pytest.mark.parametrize("exact", [False, True], ids=["observer", "exact"])
def test_batched_comparator_equals_the_pointwise_reference(exact):
    """The comparator of compare.py (regressors once, the recursion in one call, batched
    predictions) against the per-point definition, along a 4 s arm run, to 1e-12 relative."""
    from conftest import arm_scenario
    from rls_reference import rls_comparator_pointwise

    from lbcl_mj.identify.rls import rls_comparator
    from lbcl_mj.runs import run
    from lbcl_mj.sim import build

    sc = arm_scenario("vertical_circular", 4.0, stack={"t_delta": 1.0})
    result, _ = run(sc, "alg1", 0)
    setup = build(sc)
    args = (setup.truth, result.series, sc.stack.t_delta, setup.X_ot[:20], setup.f_ot[:20])
    fast = rls_comparator(*args, forget=FORGET, exact=exact)
    slow = rls_comparator_pointwise(*args, forget=FORGET, exact=exact)
    assert fast["forget"] == FORGET < 1.0 and fast["diverged"] is False
    setup.plant.close()
    for key in ("rms_f", "rms_f_offtraj", "rms_f_late", "rms_f_offtraj_late"):
        assert fast[key] == pytest.approx(slow[key], rel=1e-12, abs=0), key
    np.testing.assert_allclose(fast["params"], slow["params"], rtol=1e-12, atol=1e-12)


def textbook_rls(p, P, W, tau, forget):
    """One RLS step in matrix form, with numpy's solve: the independent reference."""
    PWt = P @ W.T
    K = np.linalg.solve(forget * np.eye(len(tau)) + W @ PWt, PWt.T).T
    P = (P - K @ PWt.T) / forget
    return p + K @ (tau - W @ p), 0.5 * (P + P.T)


def test_compiled_recursion_is_the_textbook_step_by_step():
    """rls_steps against the matrix form on a well-conditioned random problem (P(0) = I):
    every estimate and the final covariance to 1e-12; inactive steps leave them unchanged;
    rls_update is one such step."""
    rng = np.random.default_rng(3)
    K, n, m = 60, 2, 7
    W, tau = rng.normal(size=(K, n, m)), rng.normal(size=(K, n))
    active = rng.random(K) < 0.8
    for forget in (1.0, 0.97):
        st = rls_init(m, 1.0)
        history = rls_steps(W, tau, active, forget, st.p, st.P)
        p, P = np.zeros(m), np.eye(m)
        for k in range(K):
            np.testing.assert_allclose(history[k], p, rtol=1e-12, atol=1e-13)
            if active[k]:
                p, P = textbook_rls(p, P, W[k], tau[k], forget)
        np.testing.assert_allclose(st.p, p, rtol=1e-12, atol=1e-13)
        np.testing.assert_allclose(st.P, P, rtol=1e-12, atol=1e-13)
        assert not np.array_equal(history[0], st.p)
    one = rls_update(rls_init(m, 1.0), W[0], tau[0], 0.97)
    expected = textbook_rls(np.zeros(m), np.eye(m), W[0], tau[0], 0.97)
    np.testing.assert_allclose(one.p, expected[0], rtol=1e-12, atol=1e-13)
    np.testing.assert_allclose(one.P, expected[1], rtol=1e-12, atol=1e-13)


def test_grid_predictions_are_the_per_estimate_ones():
    truth = ArmTruth(SCENES[1])
    rng = np.random.default_rng(4)
    X = rng.uniform(-1, 1, (9, 4))
    R = regressors(truth, X[:, :2], X[:, 2:])
    p = true_parameters(truth)
    H = p * (1 + 0.3 * rng.normal(size=(5, p.size)))
    H[0] = 0.0  # M̂ = 0: not positive definite, f̂ = 0
    grid = predict_grid(R, H)
    for a in range(5):
        np.testing.assert_allclose(grid[a], predict_many(R, H[a]), rtol=1e-12, atol=1e-12)
    assert np.all(grid[0] == 0.0)
    np.testing.assert_allclose(predict_many(R, p), truth(X), rtol=0, atol=1e-10)


def test_a_step_whose_innovation_covariance_is_not_definite_is_skipped():
    """S = λ I + W P Wᵀ not positive definite (P has lost its definiteness): the step leaves
    p̂ and P as they were instead of taking the square root of a negative pivot (NaN)."""
    m = 3
    p, P = np.ones(m), -10.0 * np.eye(m)
    W, tau = np.eye(2, m)[None], np.array([[1.0, 2.0]])
    rls_steps(W, tau, np.ones(1, np.bool_), 0.999, p, P)
    assert np.array_equal(p, np.ones(m)) and np.array_equal(P, -10.0 * np.eye(m))
    good = np.eye(m)
    rls_steps(W, tau, np.ones(1, np.bool_), 0.999, p, good)
    assert np.all(np.isfinite(p)) and not np.array_equal(p, np.ones(m))


def test_the_comparator_that_blows_up_under_realistic_sensing_is_flagged_diverged():
    """scenarios/realistic/arm_payload.toml (encoder, filtered velocity differences, a +2 kg
    payload at 50 s): RLS's f̂ ends far worse than f̂ ≡ 0 — flagged, not a silent score; the
    nominal arm's is not."""
    from lbcl_mj.runs import run
    from lbcl_mj.scenario import load_scenario
    from lbcl_mj.studies.jobs import comparator_metrics

    sc = load_scenario(REPO / "scenarios" / "realistic" / "arm_payload.toml")
    bad = run(sc, "alg1", 0, after=comparator_metrics)[0].extra["observer"]
    assert bad["rms_f"] > DIVERGED_FACTOR * bad["rms_f_reference"] and bad["diverged"] is True
    sc = load_scenario(REPO / "scenarios" / "realistic" / "arm_multisine.toml")
    good = run(sc, "alg1", 0, after=comparator_metrics)[0].extra["observer"]
    assert good["rms_f"] < 0.5 * good["rms_f_reference"] and good["diverged"] is False

"""The informed anchor (network/regressor.py, law ``regressor_cl``): f is exactly in the span of
its features on the arm and the paper's drifts, the compiled run follows the independent
reference loop, and with the exact acceleration it recovers the identifiable parameters."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import ARM, PAPER, paper_scenario
from reference_loop import reference_loop

from lbcl_mj.network.regressor import Regressor, true_parameters
from lbcl_mj.runs import run
from lbcl_mj.scenario import load_scenario
from lbcl_mj.sim import build


@pytest.mark.parametrize(
    "scenario",
    [
        PAPER / "f1_circular.toml",
        PAPER / "f2_circular.toml",
        ARM / "circular.toml",
        ARM / "vertical_circular.toml",
        ARM.parent / "n_dof" / "linear_axis.toml",
    ],
    ids=["paper f1", "paper f2", "arm", "arm vertical", "one slide joint"],
)
def test_f_is_in_the_span_of_the_features_at_the_true_parameters(scenario):
    with build(load_scenario(scenario), "regressor_cl") as setup:
        net, truth = setup.net, setup.truth
        assert isinstance(net, Regressor)
        X = setup.X_ot[:40]
        theta = true_parameters(truth, net)
        assert theta.shape == (net.rho,)
        f = truth(X)
        np.testing.assert_allclose(net.forward(X, theta), f, rtol=0, atol=1e-9 * np.abs(f).max())
        phi, J = net.forward_jacobian(X, theta)
        np.testing.assert_allclose(np.einsum("inr,r->in", J, theta), phi, rtol=1e-12, atol=1e-12)


def test_the_compiled_run_follows_the_reference_loop():
    sc = paper_scenario("f1_circular", 6.0)
    result, theta0 = run(sc, "regressor_cl", 0)
    assert np.array_equal(theta0, np.zeros(6))
    ref = reference_loop(sc, "regressor_cl", theta0)
    s = result.series
    for key in ("q", "u", "delta_hat", "theta"):
        scale = max(1.0, float(np.abs(ref[key]).max()))
        np.testing.assert_allclose(s[key], ref[key], rtol=0, atol=1e-9 * scale, err_msg=key)
    assert np.abs(s["theta"][-1] - s["theta"][300]).max() > 1e-3


def test_with_the_exact_acceleration_it_recovers_the_arms_identifiable_parameters():
    """The arm's multisine, the exact q̈ in the stack, no σ-modification or dither, a tuned-grid
    Γ(0): θ̂ matches the true rigid-body parameters to < 1 % on the identifiable subspace (the
    span of Yᵀ over Ω: only base parameters are determined by f)."""
    changes = {
        "stack.acceleration": "exact",
        "gains.gamma2": 0.0,
        "gains.gamma3": 0.0,
        "gains.Gamma0": 100.0,
    }
    sc = load_scenario(ARM / "multisine.toml", changes)
    result, _ = run(sc, "regressor_cl", 0)
    assert not result.metrics["diverged"] and result.metrics["truth_valid"]
    with build(sc, "regressor_cl") as setup:
        net = setup.net
        theta = true_parameters(setup.truth, net)
        X = np.random.default_rng(5).uniform(-1, 1, (400, net.n_in))
        Y = net.jacobian(X, theta).reshape(-1, net.rho)
    _, sv, Vt = np.linalg.svd(Y, full_matrices=False)
    basis = Vt[sv > 1e-8 * sv[0]]  # the identifiable directions
    gap = basis @ (result.theta_final - theta)
    rel = np.linalg.norm(gap) / np.linalg.norm(basis @ theta)
    assert rel < 0.01, rel


def test_the_regressor_law_runs_only_where_the_structure_is_known():
    from lbcl_mj.sim import applicable_laws

    assert "regressor_cl" in applicable_laws(load_scenario(ARM / "circular.toml"))
    assert "regressor_cl" in applicable_laws(load_scenario(PAPER / "f2_circular.toml"))
    zero = load_scenario(PAPER / "f1_circular.toml", {"plant.drift": "zero"})
    laws = applicable_laws(zero)
    assert "regressor_cl" not in laws and {"alg1", "rbf_cl"} <= set(laws)

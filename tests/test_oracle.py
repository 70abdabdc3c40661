"""Oracle θ*: the offline fit reaches a known θ* when the target is the network itself."""

from __future__ import annotations

import numpy as np
import pytest

from lbcl_mj import DNN
from lbcl_mj.errors import ConfigError
from lbcl_mj.identify.oracle import fit_oracle


def test_oracle_recovers_a_tanh_network_target():
    rng = np.random.default_rng(0)
    net = DNN(4, [3], 2, "tanh")
    theta_star = rng.uniform(-1, 1, net.rho)
    X, X_test = rng.uniform(-1, 1, (400, 4)), rng.uniform(-1, 1, (200, 4))
    fit = fit_oracle(net, X, net.forward(X, theta_star), 0.0, rng, restarts=4)
    assert fit.rms_train < 1e-8 and len(fit.costs) == 4
    np.testing.assert_allclose(
        net.forward(X_test, fit.theta), net.forward(X_test, theta_star), rtol=0, atol=1e-7
    )


def test_oracle_on_a_linear_network_is_the_ridge_solution():
    """widths = []: Φ = v_0ᵀ X_a is linear in θ, so θ* is unique (σ = 0) and, with σ > 0,
    the ridge solution of the mean-squared loss."""
    rng = np.random.default_rng(1)
    net = DNN(4, [], 2)
    theta_star = rng.uniform(-1, 1, net.rho)
    X = rng.uniform(-1, 1, (300, 4))
    F = net.forward(X, theta_star)
    fit = fit_oracle(net, X, F, 0.0, rng, restarts=1)
    np.testing.assert_allclose(fit.theta, theta_star, rtol=0, atol=1e-9)
    sigma = 0.05
    A = net.jacobian(X, np.zeros(net.rho)).reshape(-1, net.rho) / np.sqrt(len(X))
    ridge = np.linalg.solve(A.T @ A + sigma * np.eye(net.rho), A.T @ F.ravel() / np.sqrt(len(X)))
    fit = fit_oracle(net, X, F, sigma, rng, restarts=2)
    np.testing.assert_allclose(fit.theta, ridge, rtol=0, atol=1e-8)


def test_oracle_uses_warm_starts_and_reports_the_loss_of_its_theta():
    """A random start given 3 evaluations cannot fit; the warm start at the target's own θ
    can: the fit must pick it, and its reported cost must be L(θ*) recomputed from θ*."""
    rng = np.random.default_rng(2)
    net = DNN(4, [2], 2)
    X = rng.uniform(-1, 1, (100, 4))
    theta_true = rng.uniform(-1, 1, net.rho)
    F = net.forward(X, theta_true)
    sigma = 1e-6
    fit = fit_oracle(net, X, F, sigma, rng, restarts=1, warm_starts=[theta_true], max_nfev=3)
    assert len(fit.costs) == 2 and fit.costs[0] > 100 * fit.costs[1]
    err = F - net.forward(X, fit.theta)
    assert np.abs(err).max() < 1e-3  # the target's function (σ > 0 moves θ* a little off it)
    loss = np.mean(np.sum(err * err, axis=1)) + sigma * fit.theta @ fit.theta
    assert fit.cost == pytest.approx(loss, rel=1e-9)


def test_oracle_rejects_bad_settings():
    rng = np.random.default_rng(2)
    net = DNN(4, [2], 2)
    X = rng.uniform(-1, 1, (100, 4))
    F = np.sin(X[:, :2])
    with pytest.raises(ConfigError, match="sigma"):
        fit_oracle(net, X, F, -1.0, rng)
    with pytest.raises(ConfigError, match="start"):
        fit_oracle(net, X, F, 0.0, rng, restarts=0)


@pytest.mark.parametrize("seed", range(4))
def test_the_compiled_solver_takes_scipys_trf_iterations(seed):
    """identify/trust_region.py runs least_squares(method="trf", x_scale="jac") on the normal
    equations: from the same start, the same number of evaluations, the same stop, the same
    minimum (only round-off differs)."""
    from scipy.optimize import least_squares

    from lbcl_mj.identify.trust_region import problem, solve

    rng = np.random.default_rng(seed)
    net = DNN(4, [3, 3], 2)
    X = rng.uniform(-1, 1, (300, 4))
    F = np.c_[np.sin(2 * X[:, 0]) * X[:, 1], np.cos(X[:, 2] + X[:, 3])]
    sigma, x0 = 1e-6, rng.uniform(-1, 1, net.rho)
    scale, root = 1 / np.sqrt(len(X)), np.sqrt(sigma)

    def fun(th):
        return np.concatenate([((F - net.forward(X, th)) * scale).ravel(), root * th])

    def jac(th):
        J = net.jacobian(X, th).reshape(-1, net.rho) * -scale
        return np.vstack([J, root * np.eye(net.rho)])

    ref = least_squares(fun, x0, jac=jac, method="trf", x_scale="jac", max_nfev=2000)
    got = solve(problem(net, X, F, sigma), x0, 2000)
    assert (got.nfev, got.status) == (ref.nfev, ref.status)
    assert got.cost == pytest.approx(ref.cost, rel=1e-12)
    np.testing.assert_allclose(got.x, ref.x, rtol=0, atol=1e-7)

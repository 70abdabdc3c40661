"""The three update laws: residuals as printed, and the baseline is Algorithm 1 with γ1 = γ2 = 0."""

from __future__ import annotations

import numpy as np
from conftest import paper_scenario

from lbcl_mj import DNN
from lbcl_mj.laws import LAWS, stack_residuals, update_direction
from lbcl_mj.laws.excitation import information_and_sum, stacked
from lbcl_mj.runs import run


def stack_data(seed: int = 0, N: int = 6):
    rng = np.random.default_rng(seed)
    net = DNN(4, [2, 2, 2], 2)
    theta = rng.uniform(-1, 1, net.rho)
    Xi = rng.uniform(-1, 1, (N, 4))
    phi_i, jac_i = net.forward_jacobian(Xi, theta)
    return net, theta, phi_i, jac_i, rng.normal(size=(N, 2)), rng.normal(size=(N, 2))


def test_alg1_residual_is_u_minus_u_hat():
    """eq. Implementable_Update with û_i = Δ̂_i − Φ(X_i, θ̂) (eq. est_control_input)."""
    _, theta, phi_i, jac_i, u_i, d_i = stack_data()
    u_hat = d_i - phi_i
    got = stack_residuals(LAWS["alg1"], u_i, d_i, phi_i, jac_i, theta)
    np.testing.assert_allclose(got, u_i - u_hat, rtol=0, atol=1e-14)


def test_alg2_residual_uses_the_linearised_prediction():
    """eq. Implementable_Update2: u_i − Δ̂_i + Φ′(X_i, θ̂) θ̂."""
    _, theta, phi_i, jac_i, u_i, d_i = stack_data()
    expected = np.stack([u_i[i] - d_i[i] + jac_i[i] @ theta for i in range(len(u_i))])
    got = stack_residuals(LAWS["alg2"], u_i, d_i, phi_i, jac_i, theta)
    np.testing.assert_allclose(got, expected, atol=1e-14)


def test_update_direction_matches_the_printed_sum():
    _net, theta, phi_i, jac_i, u_i, d_i = stack_data()
    J = jac_i[0]
    r = np.array([0.3, -0.7])
    resid = stack_residuals(LAWS["alg1"], u_i, d_i, phi_i, jac_i, theta)
    g1, g2 = 0.12, 0.005
    expected = J.T @ r - g1 * sum(jac_i[i].T @ resid[i] for i in range(len(resid))) - g2 * theta
    G = np.vstack([stacked(jac_i), resid.T.reshape(1, -1)])  # [Jt; εᵀ], ε in Jt's column order
    rho = len(theta)
    S, stack_sum = np.empty((rho, rho)), np.empty(rho)
    information_and_sum(G, np.empty((rho + 1, rho + 1)), S, stack_sum)
    np.testing.assert_allclose(S, sum(Ji.T @ Ji for Ji in jac_i), atol=1e-12)
    got = update_direction(J.T.copy(), r, stack_sum, theta, g1, g2)
    np.testing.assert_allclose(got, expected, atol=1e-13)


def test_baseline_is_alg1_with_zero_gains_bit_for_bit():
    """Same code path: the baseline law equals Algorithm 1 run with γ1 = γ2 = 0 exactly."""
    base, _ = run(paper_scenario("f1_circular", duration=5.0), "baseline", 3)
    zeroed = paper_scenario("f1_circular", duration=5.0, gains={"gamma1": 0.0, "gamma2": 0.0})
    alg1, _ = run(zeroed, "alg1", 3)
    for key, value in base.series.items():
        if key == "step_wall":  # wall-clock timing, not a result
            continue
        assert np.array_equal(value, alg1.series[key], equal_nan=True), key
    assert np.array_equal(base.theta_final, alg1.theta_final)


def test_cl_laws_differ_from_the_baseline_after_t_delta():
    """Sanity of the comparison itself: with γ1 > 0 the stack changes θ̂ once t ≥ t_Δ."""
    sc = paper_scenario("f1_circular", duration=4.0)
    a, _ = run(sc, "alg1", 0)
    b, _ = run(sc, "baseline", 0)
    t = a.series["t"]
    before = t < 3.0
    diff = np.abs(a.series["f_hat"] - b.series["f_hat"]).max(axis=1)
    assert diff[before].max() < diff[~before].max()
    assert not np.array_equal(a.theta_final, b.theta_final)

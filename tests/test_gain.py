"""LS gain Γ (eq. AdaptiveGamma): symmetric, positive definite, inside its eigenvalue bounds."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from lbcl_mj.laws import initial_gain, stack_information, step_gain

LAM_MIN, LAM_MAX = 1e-4, 1e4  # D3


@settings(max_examples=60, deadline=None)
@given(
    seed=st.integers(0, 2**32 - 1),
    scale=st.floats(1e-3, 1e6),
    beta=st.floats(0.0, 5.0),
    gamma1=st.floats(0.0, 10.0),
)
def test_gain_stays_spd_within_bounds(seed, scale, beta, gamma1):
    rng = np.random.default_rng(seed)
    rho, dt = 8, 0.01
    state = initial_gain(rho, 1.0)
    for _ in range(200):
        J = rng.normal(size=(int(rng.integers(1, 20)), 2, rho)) * np.sqrt(scale)
        state = step_gain(state, stack_information(J), beta, gamma1, dt, LAM_MIN, LAM_MAX)
        G = state.Gamma
        assert np.array_equal(G, G.T)
        w = np.linalg.eigvalsh(G)
        assert w[0] > LAM_MIN * (1 - 1e-9) and w[-1] < LAM_MAX * (1 + 1e-9)
        np.testing.assert_allclose(G @ state.Gamma_inv, np.eye(rho), atol=1e-6)
        assert np.isclose(state.eig_min, w[0], rtol=1e-6) and np.isclose(
            state.eig_max, w[-1], rtol=1e-6
        )


def test_gain_follows_the_ls_law_inside_the_bounds():
    rho, dt, beta, g1 = 4, 0.01, 0.5, 0.2
    S = np.diag([1.0, 2.0, 3.0, 4.0])
    state = step_gain(initial_gain(rho, 1.0), S, beta, g1, dt, LAM_MIN, LAM_MAX)
    np.testing.assert_allclose(state.Gamma_inv, np.eye(rho) + dt * (-beta * np.eye(rho) + g1 * S))


def test_gain_is_held_when_a_step_would_leave_the_bounds():
    state = initial_gain(3, 1.0)
    huge = np.eye(3) * 1e9  # would push λmin(Γ) below 1e-4
    assert step_gain(state, huge, 0.0, 1.0, 0.01, LAM_MIN, LAM_MAX) is state


def test_stack_information_is_the_sum_of_jtj():
    J = np.random.default_rng(0).normal(size=(7, 2, 5))
    expected = sum(Ji.T @ Ji for Ji in J)
    np.testing.assert_allclose(stack_information(J), expected, atol=1e-12)

"""LS gain Γ (eq. AdaptiveGamma): symmetric, positive definite, inside its eigenvalue bounds."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from lbcl_mj.laws import GainState, eig_range, initial_gain, stack_information, step_gain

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
        lo, hi = eig_range(state)
        assert np.isclose(lo, w[0], rtol=1e-6) and np.isclose(hi, w[-1], rtol=1e-6)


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


def test_forgetting_only_closed_form_equals_the_general_step():
    """S = None: Γ ← Γ/(1 − βdt) exactly as the factorised path computes it, bounds included."""
    rho, beta, dt = 6, 0.3, 0.01
    fast = initial_gain(rho, 1.0)
    slow = GainState(fast.Gamma, fast.Gamma_inv, None)  # eig unknown: the general path
    for _ in range(50):
        fast = step_gain(fast, None, beta, 0.12, dt, LAM_MIN, LAM_MAX)
        slow = step_gain(slow, None, beta, 0.12, dt, LAM_MIN, LAM_MAX)
    np.testing.assert_allclose(fast.Gamma, slow.Gamma, rtol=1e-12, atol=0)
    np.testing.assert_allclose(eig_range(fast), eig_range(slow), rtol=1e-12)
    capped = initial_gain(rho, 1.0)
    for _ in range(2000):  # forgetting alone grows Γ; it must stop below λ_Γ,max = 1.5
        capped = step_gain(capped, None, 5.0, 0.0, dt, LAM_MIN, 1.5)
    assert capped.eig[1] < 1.5 and np.linalg.eigvalsh(capped.Gamma)[-1] < 1.5

"""LS gain Γ (eq. AdaptiveGamma): symmetric, positive definite, inside its eigenvalue bounds."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

from lbcl_mj.laws import GainState, eig_range, initial_gain, stack_information, step_gain
from lbcl_mj.laws.gain import SLACK, apply_gain

LAM_MIN, LAM_MAX = 1e-4, 1e4  # D3


@settings(max_examples=60, deadline=None)
@given(
    seed=st.integers(0, 2**32 - 1),
    scale=st.floats(1e-3, 1e6),
    beta=st.floats(0.0, 5.0),
    gamma1=st.floats(0.0, 10.0),
)
@example(seed=0, scale=1.0, beta=0.0, gamma1=2.4499865792039447e-154)  # Γ⁻¹ = I + 1e-156·…
def test_gain_stays_spd_within_bounds(seed, scale, beta, gamma1):
    """Every step is either held or exactly the Euler step of eq. AdaptiveGamma; the factor
    is Γ⁻¹'s Cholesky factor, Γ (applied through it) is the inverse of Γ⁻¹, positive definite
    and strictly inside its bounds, and the monitored range is Γ's true spectrum."""
    rng = np.random.default_rng(seed)
    rho, dt = 8, 0.01
    state = initial_gain(rho, 1.0)
    for _ in range(200):
        J = rng.normal(size=(int(rng.integers(1, 20)), 2, rho)) * np.sqrt(scale)
        S = stack_information(J)
        new = step_gain(state, S, beta, gamma1, dt, LAM_MIN, LAM_MAX)
        if new is not state:
            euler = state.Gamma_inv + dt * (-beta * state.Gamma_inv + gamma1 * S)
            np.testing.assert_allclose(new.Gamma_inv, euler, rtol=1e-12, atol=0)
        state = new
        L = np.tril(state.chol)
        np.testing.assert_allclose(
            L @ L.T, state.Gamma_inv, rtol=0, atol=1e-12 * np.abs(state.Gamma_inv).max()
        )
        G = state.Gamma
        np.linalg.cholesky(G)  # raises unless Γ is positive definite
        w = np.linalg.eigvalsh(G)
        assert w[0] > LAM_MIN * (1 - 1e-9) and w[-1] < LAM_MAX * (1 + 1e-9)
        direct = np.linalg.inv(state.Gamma_inv)
        np.testing.assert_allclose(G, direct, rtol=0, atol=1e-8 * np.abs(direct).max())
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
    slow = GainState(fast.Gamma_inv, fast.chol, np.array([0.0, np.inf, 0.0]))  # bounds unknown
    for _ in range(50):
        fast = step_gain(fast, None, beta, 0.12, dt, LAM_MIN, LAM_MAX)
        slow = step_gain(slow, None, beta, 0.12, dt, LAM_MIN, LAM_MAX)
    np.testing.assert_allclose(fast.Gamma, slow.Gamma, rtol=1e-12, atol=0)
    np.testing.assert_allclose(eig_range(fast), eig_range(slow), rtol=1e-12)
    capped = initial_gain(rho, 1.0)
    for _ in range(2000):  # forgetting alone grows Γ; it must stop below λ_Γ,max = 1.5
        capped = step_gain(capped, None, 5.0, 0.0, dt, LAM_MIN, 1.5)
    assert eig_range(capped)[1] < 1.5 and np.linalg.eigvalsh(capped.Gamma)[-1] < 1.5


def test_gain_applied_through_the_factor_equals_the_direct_inverse():
    """Γx by two triangular solves with the Cholesky factor of Γ⁻¹ equals inv(Γ⁻¹) x, for a
    thin (2N < ρ) and a thick stack, after many steps."""
    rng = np.random.default_rng(4)
    rho, dt = 40, 0.01
    for rows in (6, 60):
        state = initial_gain(rho, 1.0)
        for _ in range(300):
            J = rng.normal(size=(rows, rho)) * 3.0
            state = step_gain(state, J.T @ J, 0.01, 0.12, dt, LAM_MIN, LAM_MAX)
        direct = np.linalg.inv(state.Gamma_inv)
        x = rng.normal(size=rho)
        np.testing.assert_allclose(apply_gain(state.chol, x), direct @ x, rtol=1e-10)
        np.testing.assert_allclose(state.Gamma @ state.Gamma_inv, np.eye(rho), atol=1e-9)
        L = np.linalg.cholesky(state.Gamma_inv)
        np.testing.assert_allclose(L, np.tril(state.chol), atol=1e-12)


@pytest.mark.parametrize(
    ("beta", "scale", "lam_min", "lam_max"),
    [(0.01, 4.0, 0.05, LAM_MAX), (5.0, 0.05, LAM_MIN, 1.5)],
)  # a tight λ_Γ,min that the stack pushes Γ down onto; a tight λ_Γ,max that forgetting lifts Γ to
def test_certified_acceptance_agrees_with_the_exact_eigenvalue_test(beta, scale, lam_min, lam_max):
    """Near the bounds the cheap certificate must defer to the exact test (a Cholesky
    factorisation per open side), and that test decides as the candidate's eigenvalues do."""
    rng = np.random.default_rng(5)
    rho, dt = 6, 0.01
    state = initial_gain(rho, 1.0)
    held = 0
    for _ in range(400):
        J = rng.normal(size=(8, rho)) * scale
        S = J.T @ J
        cand = state.Gamma_inv + dt * (-beta * state.Gamma_inv + 0.12 * S)
        w = np.linalg.eigvalsh(0.5 * (cand + cand.T))
        exact_ok = w[0] > 1 / lam_max and w[-1] < 1 / lam_min
        new = step_gain(state, S, beta, 0.12, dt, lam_min, lam_max)
        assert (new is not state) == exact_ok
        held += new is state
        lo, hi, _ = new.bounds
        w_new = np.linalg.eigvalsh(new.Gamma_inv)
        assert lo <= w_new[0] * (1 + 1e-12) and w_new[-1] <= hi * (1 + 1e-12)  # valid bounds
        state = new
    assert held > 10  # the bound was really reached


@pytest.mark.parametrize("top", [True, False])
def test_a_side_decided_far_inside_its_bound_gets_slack(top):
    """A bound left at its threshold (hi = 1/λ_Γ,min, or lo = 1/λ_Γ,max) with the spectrum far
    inside: the step is decided by the slack-making test, which leaves a valid bound within
    SLACK of the true extreme eigenvalue, so the next steps' certificate suffices again."""
    rng = np.random.default_rng(11)
    rho, dt, beta, gamma1 = 6, 0.01, 0.01, 0.12
    lam_min, lam_max = 1e-4, 1e4  # thresholds 1e4 and 1e-4 on Γ⁻¹'s spectrum
    J = rng.normal(size=(8, rho)) * 5.0  # γ1 dt tr S > β dt / λ_Γ,min: hi's certificate fails
    S = J.T @ J
    state = initial_gain(rho, 1.0)
    for _ in range(50):
        state = step_gain(state, S, beta, gamma1, dt, lam_min, lam_max)
    lo, hi, _ = state.bounds
    pinned = np.array([1 / lam_max, hi, 0.0]) if not top else np.array([lo, 1 / lam_min, 0.0])
    new = step_gain(GainState(state.Gamma_inv, state.chol, pinned), S, beta, gamma1, dt,
                    lam_min, lam_max)  # fmt: skip
    w = np.linalg.eigvalsh(new.Gamma_inv)
    lo, hi, _ = new.bounds
    assert lo <= w[0] * (1 + 1e-12) and w[-1] <= hi * (1 + 1e-12)  # valid
    if top:
        assert hi < 1 / lam_min and hi <= (1 + SLACK) * w[-1] * (1 + 1e-9)
    else:
        assert lo > 1 / lam_max and lo >= w[0] / (1 + SLACK) * (1 - 1e-9)
    np.testing.assert_allclose(new.Gamma_inv, state.Gamma_inv + dt * (-beta * state.Gamma_inv
                               + gamma1 * S), rtol=1e-14)  # fmt: skip

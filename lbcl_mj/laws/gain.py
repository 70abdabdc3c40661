"""Least-squares adaptation gain Γ with forgetting and eigenvalue bounds (eq. AdaptiveGamma).

    d/dt Γ⁻¹ = −β Γ⁻¹ + γ1 Σ_i Φ′ᵀ(X_i, θ̂) Φ′(X_i, θ̂)   while λ_Γ,min < λ(Γ) < λ_Γ,max,
    d/dt Γ⁻¹ = 0                                            otherwise.

Decision (discrete time, D4): Γ⁻¹ is stepped by explicit Euler and the step is *accepted only
if every eigenvalue of the resulting Γ stays strictly inside (λ_Γ,min, λ_Γ,max)*; otherwise Γ⁻¹
is held. This is the paper's switch evaluated on the candidate, so Γ never crosses its bounds.

Cost per step (issue 4: linear in the stack size N, no worse than ρ² in the network size):
- *Bounds, certified cheaply.* The state carries lo ≤ λmin(Γ⁻¹) and hi ≥ λmax(Γ⁻¹). With
  c = 1 − β dt and S = JᵀJ ⪰ 0 (J the 2N × ρ stacked Φ′), Weyl's inequality gives
  λmin(cand) ≥ c·lo and λmax(cand) ≤ c·hi + γ1 dt tr(S): when that interval is inside the
  bounds (with a 1e-9 relative margin for round-off) the step is accepted with no
  factorisation. Otherwise the candidate's eigenvalues are computed exactly (O(ρ³)); they
  decide and refresh lo, hi. Only a Γ that sits at a bound pays that every step.
- *Γ without a ρ × ρ inverse when the stack is thin.* For 2N ≥ ρ, Γ = inv(cand) (O(ρ³) ≤
  O(Nρ²)); for 2N < ρ, the Woodbury identity
  Γ⁺ = A − g A Jᵀ (I + g J A Jᵀ)⁻¹ J A, A = Γ / c, g = γ1 dt, costs O(Nρ² + N²ρ + N³).
- While only forgetting acts (before t_Δ, or γ1 = 0): Γ⁻¹ ← c Γ⁻¹, so Γ ← Γ / c exactly.
Everything is exact algebra; only round-off differs between the branches (tested).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from lbcl_mj._jit import jit

Array = np.ndarray
MARGIN = 1e-9  # relative safety margin of the certified bound test


@dataclass(frozen=True)
class GainState:
    """Γ, Γ⁻¹ and bounds = (lo, hi, exact) on the spectrum of Γ⁻¹ (exact = 1: eigenvalues)."""

    Gamma: Array
    Gamma_inv: Array
    bounds: Array


def initial_gain(rho: int, gamma0: float) -> GainState:
    """Γ(0) = γ0·I_ρ."""
    eye = np.eye(rho)
    return GainState(gamma0 * eye, eye / gamma0, np.array([1 / gamma0, 1 / gamma0, 1.0]))


def eig_range(state: GainState) -> tuple[float, float]:
    """(λmin(Γ), λmax(Γ)), for monitoring (an eigen-decomposition unless known exactly)."""
    lo, hi = spectrum_range(state.Gamma_inv, state.bounds)
    return float(lo), float(hi)


@jit
def spectrum_range(Gamma_inv: Array, bounds: Array):
    """(λmin(Γ), λmax(Γ)) from exact bounds on Γ⁻¹'s spectrum, else by eigvalsh(Γ⁻¹)."""
    if bounds[2]:
        return 1.0 / bounds[1], 1.0 / bounds[0]
    w = np.linalg.eigvalsh(Gamma_inv)
    return 1.0 / w[-1], 1.0 / w[0]


@jit
def gain_inverse_rate(Gamma_inv: Array, S: Array, beta: float, gamma1: float) -> Array:
    """Active branch of eq. (AdaptiveGamma); S = Σ_i Φ′ᵢᵀΦ′ᵢ."""
    return -beta * Gamma_inv + gamma1 * S


@jit
def _inside(lo: float, hi: float, lam_min: float, lam_max: float) -> bool:
    """λ(Γ) ∈ (λ_min, λ_max) ⟺ λ(Γ⁻¹) ∈ (1/λ_max, 1/λ_min)."""
    return lo > 1.0 / lam_max and hi < 1.0 / lam_min


@jit
def _woodbury(Gamma: Array, J: Array, c: float, g: float) -> Array:
    """(c Γ⁻¹ + g JᵀJ)⁻¹ = A − g A Jᵀ (I + g J A Jᵀ)⁻¹ J A, A = Γ / c, from Γ in
    O(mρ² + m²ρ + m³) for J of shape (m, ρ); no division by g, so any g ≥ 0 is safe."""
    A = Gamma / c
    G = J @ A
    K = np.eye(J.shape[0]) + g * (G @ J.T)
    return A - g * (G.T @ np.linalg.solve(K, G))


@jit
def gain_update(Gamma, Gamma_inv, bounds, S, J, beta, gamma1, dt, lam_min, lam_max):
    """One step of Γ⁻¹ (see the module docstring); returns (Γ, Γ⁻¹, bounds, accepted).

    J (2N × ρ) is the stacked Φ′ with S = JᵀJ; no stack term when γ1 = 0 or J has no rows.
    """
    c = 1.0 - beta * dt
    lo, hi, exact = bounds[0], bounds[1], bounds[2]
    if gamma1 == 0.0 or J.shape[0] == 0:  # forgetting only: exact closed form
        cand_bounds = np.array([lo * c, hi * c, exact])
        if not _inside(lo * c, hi * c, lam_min, lam_max):
            if exact:
                return Gamma, Gamma_inv, bounds, False
            w = np.linalg.eigvalsh(Gamma_inv * c)
            if not _inside(w[0], w[-1], lam_min, lam_max):
                return Gamma, Gamma_inv, bounds, False
            cand_bounds = np.array([w[0], w[-1], 1.0])
        return Gamma / c, Gamma_inv * c, cand_bounds, True
    cand = Gamma_inv + dt * gain_inverse_rate(Gamma_inv, S, beta, gamma1)
    cand = 0.5 * (cand + cand.T)
    cert_lo = c * lo * (1.0 - MARGIN)
    cert_hi = (c * hi + gamma1 * dt * np.trace(S)) * (1.0 + MARGIN)
    if _inside(cert_lo, cert_hi, lam_min, lam_max):
        new_bounds = np.array([cert_lo, cert_hi, 0.0])
    else:
        w = np.linalg.eigvalsh(cand)
        if not _inside(w[0], w[-1], lam_min, lam_max):
            return Gamma, Gamma_inv, bounds, False
        new_bounds = np.array([w[0], w[-1], 1.0])
    thick = J.shape[0] >= J.shape[1]
    new = np.linalg.inv(cand) if thick else _woodbury(Gamma, J, c, gamma1 * dt)
    return 0.5 * (new + new.T), cand, new_bounds, True


def step_gain(
    state: GainState,
    S: Array | None,
    beta: float,
    gamma1: float,
    dt: float,
    lam_min: float,
    lam_max: float,
    J: Array | None = None,
) -> GainState:
    """One step of eq. (AdaptiveGamma) on a :class:`GainState` (``S = None``: no stack term).

    ``J`` is the stacked Jacobian (2N × ρ) with JᵀJ = S, required with S: its row count
    picks the direct inverse (2N ≥ ρ) or the Woodbury update (2N < ρ).
    """
    rho = len(state.Gamma)
    if S is None:
        S, J = np.zeros((rho, rho)), np.zeros((0, rho))
    elif J is None:
        raise ValueError("step_gain: the stacked Jacobian J (with JᵀJ = S) is required with S")
    G, G_inv, bounds, accepted = gain_update(
        state.Gamma, state.Gamma_inv, state.bounds, S, J, beta, gamma1, dt, lam_min, lam_max
    )
    return GainState(G, G_inv, bounds) if accepted else state

"""Least-squares adaptation gain Γ with forgetting and eigenvalue bounds (eq. AdaptiveGamma).

    d/dt Γ⁻¹ = −β Γ⁻¹ + γ1 Σ_i Φ′ᵀ(X_i, θ̂) Φ′(X_i, θ̂)   while λ_Γ,min < λ(Γ) < λ_Γ,max,
    d/dt Γ⁻¹ = 0                                            otherwise.

Decision (discrete time, D4): Γ⁻¹ is stepped by explicit Euler and the step is *accepted only
if every eigenvalue of the resulting Γ stays strictly inside (λ_Γ,min, λ_Γ,max)*; otherwise Γ⁻¹
is held. This is the paper's switch evaluated on the candidate instead of the current value,
so Γ can never cross its bounds between two control steps. The test is exact and cheap:
λ(Γ) ∈ (λ_min, λ_max) ⟺ Γ⁻¹ − I/λ_max ≻ 0 and I/λ_min − Γ⁻¹ ≻ 0, two Cholesky factorisations
(no eigen-decomposition per step). Γ is then the symmetrised inverse of the accepted Γ⁻¹.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

Array = np.ndarray


@dataclass(frozen=True)
class GainState:
    """Γ and its inverse; ``eig`` = (λmin(Γ), λmax(Γ)) while it is known without computing it."""

    Gamma: Array
    Gamma_inv: Array
    eig: tuple[float, float] | None = None


def initial_gain(rho: int, gamma0: float) -> GainState:
    """Γ(0) = γ0·I_ρ."""
    eye = np.eye(rho)
    return GainState(gamma0 * eye, eye / gamma0, (gamma0, gamma0))


def eig_range(state: GainState) -> tuple[float, float]:
    """(λmin(Γ), λmax(Γ)), for monitoring (an eigen-decomposition unless already known)."""
    if state.eig is not None:
        return state.eig
    w = np.linalg.eigvalsh(state.Gamma_inv)
    return float(1.0 / w[-1]), float(1.0 / w[0])


def _positive_definite(A: Array) -> bool:
    try:
        np.linalg.cholesky(A)
    except np.linalg.LinAlgError:
        return False
    return True


def gain_inverse_rate(Gamma_inv: Array, S: Array, beta: float, gamma1: float) -> Array:
    """Active branch of eq. (AdaptiveGamma); S = Σ_i Φ′ᵢᵀΦ′ᵢ."""
    return -beta * Gamma_inv + gamma1 * S


def step_gain(
    state: GainState,
    S: Array | None,
    beta: float,
    gamma1: float,
    dt: float,
    lam_min: float,
    lam_max: float,
) -> GainState:
    """One Euler step of Γ⁻¹, accepted only if Γ stays inside its bounds.

    ``S = None`` means no stack term (before t_Δ, or γ1 = 0): then Γ⁻¹ ← (1 − β dt) Γ⁻¹ exactly,
    so Γ ← Γ / (1 − β dt) and its known eigenvalues scale the same way — no factorisation.
    """
    if (S is None or gamma1 == 0.0) and state.eig is not None:
        return _forget_only(state, 1.0 - beta * dt, lam_min, lam_max)
    cand = state.Gamma_inv + dt * gain_inverse_rate(state.Gamma_inv, 0.0 if S is None else S,
                                                    beta, gamma1)  # fmt: skip
    cand = 0.5 * (cand + cand.T)
    eye = np.eye(len(cand))
    if not (_positive_definite(cand - eye / lam_max) and _positive_definite(eye / lam_min - cand)):
        return state
    Gamma = np.linalg.inv(cand)
    return GainState(0.5 * (Gamma + Gamma.T), cand)


def _forget_only(state: GainState, c: float, lam_min: float, lam_max: float) -> GainState:
    lo, hi = state.eig[0] / c, state.eig[1] / c
    if not (lam_min < lo and hi < lam_max):
        return state
    return GainState(state.Gamma / c, state.Gamma_inv * c, (lo, hi))

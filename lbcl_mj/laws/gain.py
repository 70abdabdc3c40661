"""Least-squares adaptation gain Γ with forgetting and eigenvalue bounds (eq. AdaptiveGamma).

    d/dt Γ⁻¹ = −β Γ⁻¹ + γ1 Σ_i Φ′ᵀ(X_i, θ̂) Φ′(X_i, θ̂)   while λ_Γ,min < λ(Γ) < λ_Γ,max,
    d/dt Γ⁻¹ = 0                                            otherwise.

Decision (discrete time, D4): Γ⁻¹ is stepped by explicit Euler and the step is *accepted only
if every eigenvalue of the resulting Γ stays strictly inside (λ_Γ,min, λ_Γ,max)*; otherwise Γ⁻¹
is held. This is the paper's switch evaluated on the candidate instead of the current value,
so Γ can never cross its bounds between two control steps. Γ is formed from the same
eigen-decomposition (Γ = V diag(1/w) Vᵀ), so it is symmetric to the last bit and positive
definite whenever it is accepted.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

Array = np.ndarray


@dataclass(frozen=True)
class GainState:
    """Γ, its inverse, and Γ's eigenvalue range (for monitoring)."""

    Gamma: Array
    Gamma_inv: Array
    eig_min: float  # λmin(Γ) [-]
    eig_max: float  # λmax(Γ) [-]


def initial_gain(rho: int, gamma0: float) -> GainState:
    """Γ(0) = γ0·I_ρ."""
    eye = np.eye(rho)
    return GainState(gamma0 * eye, eye / gamma0, gamma0, gamma0)


def gain_inverse_rate(Gamma_inv: Array, S: Array, beta: float, gamma1: float) -> Array:
    """Active branch of eq. (AdaptiveGamma); S = Σ_i Φ′ᵢᵀΦ′ᵢ."""
    return -beta * Gamma_inv + gamma1 * S


def step_gain(
    state: GainState,
    S: Array,
    beta: float,
    gamma1: float,
    dt: float,
    lam_min: float,
    lam_max: float,
) -> GainState:
    """One Euler step of Γ⁻¹, accepted only if Γ stays inside its bounds."""
    cand = state.Gamma_inv + dt * gain_inverse_rate(state.Gamma_inv, S, beta, gamma1)
    cand = 0.5 * (cand + cand.T)
    w, V = np.linalg.eigh(cand)  # eigenvalues of Γ⁻¹, ascending
    if not (w[0] > 1.0 / lam_max and w[-1] < 1.0 / lam_min):
        return state
    Gamma = (V / w) @ V.T
    Gamma = 0.5 * (Gamma + Gamma.T)
    return GainState(Gamma, cand, float(1.0 / w[-1]), float(1.0 / w[0]))

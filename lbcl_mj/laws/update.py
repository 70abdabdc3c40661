"""The three weight update laws behind one interface (Sec. IV; Sec. VI baseline).

All three share

    θ̂̇ = proj( Γ( Φ′ᵀ(X, θ̂) r − γ1 Σ_i Φ′ᵀ(X_i, θ̂) ε_i − γ2 θ̂ ) )

and differ only in the stack residual ε_i:

- ``alg1`` (eq. Implementable_Update): ε_i = u_i − û_i with û_i = Δ̂_i − Φ(X_i, θ̂)
  (eq. est_control_input), i.e. ε_i = u_i − Δ̂_i + Φ(X_i, θ̂).
- ``alg2`` (eq. Implementable_Update2): ε_i = u_i − Δ̂_i + Φ′(X_i, θ̂) θ̂.
- ``baseline`` (Lb-DNN, Patil et al. 2022): ``alg1`` with γ1 = γ2 = 0, through this very code
  (:func:`effective_gains` zeroes the gains; nothing else is different).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from lbcl_mj._jit import jit
from lbcl_mj.errors import ConfigError
from lbcl_mj.laws.dither import DITHER_GAMMA, DITHER_PROJ
from lbcl_mj.laws.projection import clip_to_set, smooth_projection

Array = np.ndarray


@dataclass(frozen=True)
class Law:
    """An update law: which stack prediction it uses, and whether it zeroes γ1, γ2."""

    name: str
    prediction: str  # "output": Φ(X_i, θ̂); "linearized": Φ′(X_i, θ̂) θ̂
    concurrent: bool  # False → γ1 = γ2 = 0 (the baseline)


LAWS: dict[str, Law] = {
    "alg1": Law("alg1", "output", True),
    "alg2": Law("alg2", "linearized", True),
    "baseline": Law("baseline", "output", False),
}


def get_law(name: str) -> Law:
    """Look a law up by name; raise :class:`ConfigError` naming the choices."""
    try:
        return LAWS[name]
    except KeyError:
        raise ConfigError(f"unknown law {name!r}; expected one of {sorted(LAWS)}") from None


def effective_gains(law: Law, gamma1: float, gamma2: float) -> tuple[float, float]:
    """(γ1, γ2) as the law uses them: the baseline runs with γ1 = γ2 = 0 (Sec. VI)."""
    return (gamma1, gamma2) if law.concurrent else (0.0, 0.0)


def stack_residuals(
    law: Law, u_i: Array, delta_i: Array, phi_i: Array, jac_i: Array, theta: Array
) -> Array:
    """ε_i for every stack point, shape (N, n)."""
    return residuals(u_i, delta_i, phi_i, jac_i, theta, law.prediction == "linearized")


@jit
def residuals(u_i, delta_i, phi_i, jac_i, theta, linearized: bool):
    """ε_i = u_i − Δ̂_i + (Φ′(X_i, θ̂) θ̂ if ``linearized`` else Φ(X_i, θ̂))."""
    if linearized:
        N, n, rho = jac_i.shape
        return u_i - delta_i + (jac_i.reshape(N * n, rho) @ theta).reshape(N, n)
    return u_i - delta_i + phi_i


@jit
def update_direction(
    jac: Array, r: Array, jac_i: Array, resid_i: Array, theta: Array, gamma1: float, gamma2: float
) -> Array:
    """τ = Φ′ᵀ r − γ1 Σ_i Φ′ᵢᵀ ε_i − γ2 θ̂ (the bracket inside Γ(·))."""
    tau = jac.T @ r - gamma2 * theta
    if gamma1 != 0.0 and len(resid_i):
        N, n, rho = jac_i.shape
        tau -= gamma1 * (jac_i.reshape(N * n, rho).T @ resid_i.reshape(N * n))
    return tau


@jit
def stack_information(jac_i: Array) -> Array:
    """S = Σ_i Φ′ᵀ(X_i, θ̂)Φ′(X_i, θ̂) as one matrix product (ρ × ρ)."""
    N, n, rho = jac_i.shape
    flat = jac_i.reshape(N * n, rho)
    return flat.T @ flat


@jit
def theta_step(
    theta: Array,
    tau: Array,
    Gamma: Array,
    dither_value: float,
    placement: int,
    theta_bar: float,
    eps: float,
    dt: float,
) -> Array:
    """One Euler step θ̂ ← θ̂ + dt·proj(Γτ + γ3 d(t) 1_ρ), kept in Π_ε (decisions D2, D4).

    ``dither_value`` is γ3·d(t); ``placement`` is the index in ``dither.PLACEMENTS`` of
    "proj" (inside proj, outside Γ), "gamma" (inside Γ) or "none".
    """
    if placement == DITHER_GAMMA:
        v = Gamma @ (tau + dither_value)
    elif placement == DITHER_PROJ:
        v = Gamma @ tau + dither_value
    else:
        v = Gamma @ tau
    rate = smooth_projection(theta, v, Gamma, theta_bar, eps)
    return clip_to_set(theta + dt * rate, theta_bar, eps)

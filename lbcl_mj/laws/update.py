"""The update laws' shared step (Sec. IV; Sec. VI baseline): the stack residuals, the bracket
inside Γ(·), and the projected Euler step of θ̂.

    θ̂̇ = proj( Γ( Φ′ᵀ(X, θ̂) r − γ1 Σ_i Φ′ᵀ(X_i, θ̂) ε_i − γ2 θ̂ ) )

The laws differ only in ε_i (:func:`residuals`, by the ids of ``laws/family.RESIDUALS``) and
in the gains they set themselves (``Law.overrides``: the baseline is this very code with
γ1 = γ2 = 0). The family of laws is ``laws/family.py``.
"""

from __future__ import annotations

import numpy as np

from lbcl_mj._jit import jit
from lbcl_mj.laws.dither import DITHER_GAMMA, DITHER_PROJ
from lbcl_mj.laws.excitation import stacked
from lbcl_mj.laws.family import LINEARIZED, Law
from lbcl_mj.laws.gain import gain_times
from lbcl_mj.laws.projection import clip_to_set, smooth_projection

Array = np.ndarray


def stack_residuals(
    law: Law, u_i: Array, delta_i: Array, phi_i: Array, jac_i: Array, theta: Array
) -> Array:
    """ε_i of ``law`` for every stack point, shape (N, n); ``jac_i`` (N, n, ρ)."""
    ones = np.ones(u_i.shape[1])
    return residuals(u_i, delta_i, ones, phi_i, stacked(jac_i), theta, law.residual).T


@jit
def residuals(u_i, delta_i, scale, phi_i, Jt, theta, residual: int):
    """ε_i = u_i/s − Δ̂_i/s + Φ(X_i, θ̂) (``OUTPUT``, Algorithm 1), or u_i/s − Δ̂_i/s +
    Φ′(X_i, θ̂) θ̂ (``LINEARIZED``, Algorithm 2), returned transposed, (n, N) — the order of
    Jt's columns (ρ, n·N, ``excitation.stacked``); u_i, Δ̂_i, Φ(X_i) (N, n); ``scale`` the
    f-scale s (n,) the laws divide the problem by (sim/step.py; ones: none)."""
    N, n = u_i.shape
    out = (theta @ Jt).reshape((n, N)) if residual == LINEARIZED else phi_i.T.copy()
    for o in range(n):
        for i in range(N):
            out[o, i] += u_i[i, o] / scale[o] - delta_i[i, o] / scale[o]
    return out


@jit
def update_direction(
    jt: Array, r: Array, stack_sum: Array, theta: Array, gamma1: float, gamma2: float
) -> Array:
    """τ = Φ′ᵀ r − γ1 Σ_i Φ′ᵢᵀ ε_i − γ2 θ̂ (the bracket inside Γ(·)); jt = Φ′ᵀ at X (ρ, n),
    ``stack_sum`` = Σ_i Φ′ᵢᵀ ε_i (ρ,) — Jt ε, formed with the stack's S
    (``excitation.information_and_sum``) — or empty without a stack."""
    tau = jt @ r - gamma2 * theta
    if gamma1 != 0.0 and stack_sum.size:
        tau -= gamma1 * stack_sum
    return tau


@jit
def theta_step(
    theta: Array,
    tau: Array,
    chol: Array,
    dither_value: float,
    placement: int,
    theta_bar: float,
    eps: float,
    dt: float,
) -> Array:
    """One Euler step θ̂ ← θ̂ + dt·proj(Γτ + γ3 d(t) 1_ρ), kept in Π_ε (decisions D2, D4);
    Γ given by ``chol``, the Cholesky factor of Γ⁻¹ (``laws/gain.py``).

    ``dither_value`` is γ3·d(t); ``placement`` is the index in ``dither.PLACEMENTS`` of
    "proj" (inside proj, outside Γ), "gamma" (inside Γ) or "none".
    """
    if placement == DITHER_GAMMA:
        v = gain_times(chol, tau + dither_value)
    elif placement == DITHER_PROJ:
        v = gain_times(chol, tau) + dither_value
    else:
        v = gain_times(chol, tau)
    rate = smooth_projection(theta, v, chol, theta_bar, eps)
    return clip_to_set(theta + dt * rate, theta_bar, eps)

"""Smooth parameter projection (Krstić, Kanellakopoulos, Kokotović 1995, App. E).

Convex function 𝒫(θ) = θᵀθ − θ̄². The projection keeps θ̂ in
Π_ε = {𝒫(θ) ≤ ε} = {‖θ‖ ≤ √(θ̄² + ε)}: the ball Θ of radius θ̄ (docs/decisions.md, D3) plus a
boundary layer of width ε (default ε = 0.1·θ̄²). For an update direction v (the argument of
proj(·) in eqs. Implementable_Update and Implementable_Update2, already multiplied by Γ):

    Proj(v) = v                                   if 𝒫(θ) ≤ 0 or ∇𝒫ᵀv ≤ 0,
    Proj(v) = v − c(θ) Γ∇𝒫 (∇𝒫ᵀv) / (∇𝒫ᵀΓ∇𝒫)       otherwise, c(θ) = min(1, 𝒫(θ)/ε).

Then d𝒫/dt = (1 − c)∇𝒫ᵀv ≤ 0 on the outer boundary, so the continuous flow never leaves Π_ε.
Decision (discrete time, D4): an explicit Euler step can still overshoot the boundary layer
by O(dt²), so :func:`clip_to_set` maps the stepped θ̂ radially back onto Π_ε. For steps that
the continuous property already keeps inside, the clip does nothing.
"""

from __future__ import annotations

import math

import numpy as np

from lbcl_mj._jit import jit
from lbcl_mj.laws.gain import gain_times

Array = np.ndarray


@jit
def outer_radius(theta_bar: float, eps: float) -> float:
    """Radius of Π_ε = {θᵀθ − θ̄² ≤ ε}."""
    return math.sqrt(theta_bar * theta_bar + eps)


@jit
def smooth_projection(theta: Array, v: Array, chol: Array, theta_bar: float, eps: float) -> Array:
    """Proj(v) at θ̂ = ``theta`` with the Γ-weighted correction of App. E; Γ is given by the
    Cholesky factor of Γ⁻¹ (``laws/gain.py``)."""
    P = float(theta @ theta) - theta_bar * theta_bar
    if P <= 0.0:
        return v
    grad = 2.0 * theta
    gv = float(grad @ v)
    if gv <= 0.0:
        return v
    c = min(1.0, P / eps)
    Gg = gain_times(chol, grad)
    return v - (c * gv / float(grad @ Gg)) * Gg


@jit
def clip_to_set(theta: Array, theta_bar: float, eps: float) -> Array:
    """Radial map back onto Π_ε after a discrete step (no-op inside)."""
    radius = outer_radius(theta_bar, eps)
    norm = float(np.linalg.norm(theta))
    if norm <= radius:
        return theta
    return theta * (radius / norm)

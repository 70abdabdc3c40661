"""Tracking errors (eqs. error, resError) and the control law (eq. u)."""

from __future__ import annotations

import numpy as np

from lbcl_mj._jit import jit

Array = np.ndarray


@jit
def tracking_errors(
    x: Array, xdot: Array, x_d: Array, xdot_d: Array, alpha1: float
) -> tuple[Array, Array, Array]:
    """e = x − x_d, ė = ẋ − ẋ_d, r = ė + α1 e."""
    e = x - x_d
    edot = xdot - xdot_d
    return e, edot, edot + alpha1 * e


@jit
def control_law(
    xdd_d: Array, phi: Array, r: Array, e: Array, edot: Array, k1: float, alpha1: float
) -> Array:
    """u = ẍ_d − Φ(X, θ̂) − k1 r − e − α1 ė (eq. u)."""
    return xdd_d - phi - k1 * r - e - alpha1 * edot

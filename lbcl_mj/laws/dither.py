"""Exploration dither of Remark (time varying disturbance) and its placement (decision D2).

d(t) = cos²(0.2t) + sin²(2t)cos(0.1t) + sin²(−1.2t)cos(0.5t) + sin²(t), scalar as printed;
the R^ρ-valued dither is γ3·d(t)·1_ρ. Placement ("proj" default): added to θ̂̇ inside
proj(·) but outside Γ; "gamma": inside Γ(·); "none": no dither. Compiled code takes the
placement's index in :data:`PLACEMENTS` (an integer: numba types strings slowly).
"""

from __future__ import annotations

import math

from lbcl_mj._jit import jit

PLACEMENTS = ("proj", "gamma", "none")
DITHER_PROJ, DITHER_GAMMA, DITHER_NONE = range(3)  # indices into PLACEMENTS


@jit
def dither(t: float) -> float:
    """The paper's scalar d(t) (Sec. VI) at time t [s]."""
    return (
        math.cos(0.2 * t) ** 2
        + math.sin(2.0 * t) ** 2 * math.cos(0.1 * t)
        + math.sin(-1.2 * t) ** 2 * math.cos(0.5 * t)
        + math.sin(t) ** 2
    )

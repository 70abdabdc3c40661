"""Exploration dither of Remark (time varying disturbance) and its placement (decision D2).

Shapes (``dither.shape``): "printed" (default, Sec. VI)
    d(t) = cos²(0.2t) + sin²(2t)cos(0.1t) + sin²(−1.2t)cos(0.5t) + sin²(t);
"group" (the authors' group's later code, docs/paper_as_run.md, "Evidence"; always
positive, mean ≈ 3)
    d(t) = cos²(0.2t) + sin²(2t)(1 + cos 0.1t) + sin²(1.2t)(1 + cos 0.5t) + (sin t + 1)².
The R^ρ-valued dither is γ3·d(t)·1_ρ. Placement ("proj" default): added to θ̂̇ inside
proj(·) but outside Γ; "gamma": inside Γ(·), i.e. added to the bracket Γ multiplies (the
group's code); "none": no dither. Compiled code takes the indices in :data:`PLACEMENTS` and
:data:`SHAPES` (integers: numba types strings slowly).
"""

from __future__ import annotations

import math

from lbcl_mj._jit import jit

PLACEMENTS = ("proj", "gamma", "none")
DITHER_PROJ, DITHER_GAMMA, DITHER_NONE = range(3)  # indices into PLACEMENTS
SHAPES = ("printed", "group")
PRINTED, GROUP = range(2)  # indices into SHAPES


@jit
def dither(t: float, shape: int = PRINTED) -> float:
    """The scalar d(t) of ``shape`` (an index into :data:`SHAPES`) at time t [s]."""
    if shape == GROUP:
        return (
            math.cos(0.2 * t) ** 2
            + math.sin(2.0 * t) ** 2 * (1.0 + math.cos(0.1 * t))
            + math.sin(1.2 * t) ** 2 * (1.0 + math.cos(0.5 * t))
            + (math.sin(t) + 1.0) ** 2
        )
    return (
        math.cos(0.2 * t) ** 2
        + math.sin(2.0 * t) ** 2 * math.cos(0.1 * t)
        + math.sin(-1.2 * t) ** 2 * math.cos(0.5 * t)
        + math.sin(t) ** 2
    )

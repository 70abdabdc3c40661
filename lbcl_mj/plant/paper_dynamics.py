"""The paper's unknown drifts f1, f2 (Sec. VI), one home for both uses.

Each drift is written once, with numpy's functions, so the same expression serves
(i) the physics step, compiled by numba into MuJoCo's passive-force callback
(:mod:`lbcl_mj.plant.native_force`; on floats from Python where that is off), and
(ii) the ground truth for scoring, on arrays (batched: ``truth.PaperDrift``).
sech²(y) is written 1 − tanh²(y), which is finite for every y.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from lbcl_mj._jit import jit

Array = np.ndarray


def f1(x1, x2, v1, v2):
    """f1(x, ẋ) of Sec. VI [N m]."""
    a = np.sin(x1 + x2) * np.cos(v1 - v2)
    b = np.cos(x1) * np.sin(x2) * np.cos(v1) * np.sin(v2)
    return a + b, b - a * np.sin(x1)


def f2(x1, x2, v1, v2):
    """f2(x, ẋ) of Sec. VI [N m]; sech²(y) = 1 − tanh²(y)."""
    t_x1, t_v, t_x2 = np.tanh(x1), np.tanh(v1 + v2), np.tanh(x2)
    return x1 * v2 * t_x2 + (1.0 - t_x1 * t_x1), (1.0 - t_v * t_v) - (1.0 - t_x2 * t_x2)


def zero(x1, x2, v1, v2):
    """f = 0 (for tests of the loop and observer)."""
    return 0.0 * x1, 0.0 * x2


DRIFTS: dict[str, Callable] = {"f1": f1, "f2": f2, "zero": zero}
DRIFT_IDS = {"zero": 0, "f1": 1, "f2": 2}  # for compiled code (native callback, compiled loop)
_f1, _f2 = jit(f1), jit(f2)


@jit
def drift_by_id(drift: int, x1: float, x2: float, v1: float, v2: float):
    """f(x, ẋ) of the drift with id ``DRIFT_IDS[name]``, on floats (compiled callers)."""
    if drift == 1:
        return _f1(x1, x2, v1, v2)
    if drift == 2:
        return _f2(x1, x2, v1, v2)
    return 0.0, 0.0

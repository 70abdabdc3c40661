"""The paper's unknown drifts f1, f2 (Sec. VI), one home for both uses.

Each drift is written once over a math module ``m`` so the same expression serves
(i) the physics step, on Python floats with ``math`` (fast, scalar), and
(ii) the ground truth for scoring, on arrays with ``numpy`` (batched).
sech²(y) is written 1 − tanh²(y), which is finite for every y.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from lbcl_mj.errors import ConfigError

Array = np.ndarray


def f1(x1, x2, v1, v2, m=np):
    """f1(x, ẋ) of Sec. VI [N m]."""
    a = m.sin(x1 + x2) * m.cos(v1 - v2)
    b = m.cos(x1) * m.sin(x2) * m.cos(v1) * m.sin(v2)
    return a + b, b - a * m.sin(x1)


def _sech2(y, m):
    t = m.tanh(y)
    return 1.0 - t * t


def f2(x1, x2, v1, v2, m=np):
    """f2(x, ẋ) of Sec. VI [N m]."""
    return x1 * v2 * m.tanh(x2) + _sech2(x1, m), _sech2(v1 + v2, m) - _sech2(x2, m)


def zero(x1, x2, v1, v2, m=np):
    """f = 0 (for tests of the loop and observer)."""
    return 0.0 * x1, 0.0 * x2


DRIFTS: dict[str, Callable] = {"f1": f1, "f2": f2, "zero": zero}


class PaperDrift:
    """A named paper drift, as a batched truth f(X) and as a per-step generalized force."""

    def __init__(self, name: str) -> None:
        if name not in DRIFTS:
            raise ConfigError(f"unknown drift {name!r}; expected one of {sorted(DRIFTS)}")
        self.name = name
        self._f = DRIFTS[name]

    def __call__(self, X: Array) -> Array:
        """f(X) for X = [x; ẋ] of shape (N, 4); returns (N, 2)."""
        X = np.asarray(X, dtype=float)
        a, b = self._f(X[:, 0], X[:, 1], X[:, 2], X[:, 3], np)
        return np.stack([np.broadcast_to(a, X.shape[:1]), np.broadcast_to(b, X.shape[:1])], 1)

    def force(self, q: Array, v: Array) -> tuple[float, float]:
        """f(q, q̇) at one state, on floats (used inside the physics step)."""
        return self._f(float(q[0]), float(q[1]), float(v[0]), float(v[1]), math)

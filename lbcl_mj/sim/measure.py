"""What the controller measures: the seam between MuJoCo's state and the controller's X.

The control step reads the plant's true state X = [q; q̇] (MuJoCo's ``qpos``, ``qvel``) and
hands the controller :func:`measure`'s X̂ — today the identity, X̂ = X, exact as the paper, the
group's code and Patil's MATLAB assume. A measurement model (noise, encoder quantization,
velocity estimates, delay) is a change of this module alone: :class:`Sensing` carries its
settings and its memory between steps (both empty for the identity), the record keeps X and X̂
apart (``layout.py``), and scoring keeps using the true X.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from lbcl_mj._jit import jit

Array = np.ndarray


class Sensing(NamedTuple):
    """A measurement model's settings and its state between control steps."""

    params: Array  # (p,) settings (none for the identity)
    state: Array  # (s,) memory: delay lines, filter states (none for the identity)


def identity() -> Sensing:
    """The exact measurement, X̂ = X."""
    return Sensing(np.zeros(0), np.zeros(0))


@jit
def measure(k: int, X: Array, sensing: Sensing) -> Array:
    """X̂ at control step k from the true X = [q; q̇] (2n,): today X itself."""
    return X

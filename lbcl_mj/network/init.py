"""θ̂(0): the distributions a study can draw the initial weights from (``initial.theta_init``).

- ``"uniform"`` (default, Sec. VI as printed): θ̂(0) ~ U(theta_low, theta_high)^ρ, one draw
  of ρ numbers — exactly the draw every earlier result used.
- ``"xavier"`` (the group's later code, docs/paper_as_run.md, "Evidence"): per layer v_j,
  every entry ~ N(0, 2/(L_j + L_{j+1})) with L_j = fan-in + 1 (the bias row) and
  L_{j+1} = fan-out, drawn layer by layer in θ's column-major order.
- ``"patil"`` (the baseline author's MATLAB): 0.5·U(−1, 1)^ρ.

Randomness comes only from the ``numpy.random.Generator`` passed in.
"""

from __future__ import annotations

import numpy as np

from lbcl_mj.errors import ConfigError

Array = np.ndarray
THETA_INITS = ("uniform", "xavier", "patil")


def xavier_std(rows: int, cols: int) -> float:
    """Standard deviation √(2/(fan_in + 1 + fan_out)) of a layer of shape (rows, cols)."""
    return float(np.sqrt(2.0 / (rows + cols)))


def draw_theta(
    net, rng: np.random.Generator, how: str = "uniform", low: float = -1.0, high: float = 1.0
) -> Array:
    """θ̂(0) of ``net`` drawn as ``how`` says (module docstring)."""
    if how == "uniform":
        return rng.uniform(low, high, size=net.rho)
    if how == "patil":
        return 0.5 * rng.uniform(-1.0, 1.0, size=net.rho)
    if how == "xavier":
        layers = [rng.normal(0.0, xavier_std(r, c), size=(r, c)) for r, c in net.shapes]
        return net.flatten(layers)
    raise ConfigError(f"initial.theta_init must be one of {THETA_INITS}, got {how!r}")

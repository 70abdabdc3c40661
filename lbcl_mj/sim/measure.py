"""What the controller measures: the seam between MuJoCo's state and the controller's X̂.

The control step reads the plant's true state X = [q; q̇] (MuJoCo's ``qpos``, ``qvel``) and
hands the controller :func:`measure`'s X̂. By default X̂ = X, exact, as the paper, the group's
code and Patil's MATLAB assume. The ``[sensing]`` section of a scenario (every option off by
default, and then bit for bit the exact path) models a real arm's sensing, in this order:

1. position noise: q + N(0, σ_q²) per joint (``sensing.position_noise`` [rad or m]);
2. encoder quantization: rounded to the nearest multiple of 2π/counts (a hinge) or 1/counts
   (a slide) (``sensing.counts``, per revolution or per metre);
3. velocity: MuJoCo's q̇ plus N(0, σ_v²) (``sensing.velocity = "exact"``,
   ``sensing.velocity_noise``), or the backward difference of the measured position,
   (q̂_k − q̂_{k−1})/dt, zero at the first step (``"difference"``);
4. a low-pass on the velocity, of order 1 or 2 (cascaded first-order sections
   y ← y + a(v − y), a = 1 − exp(−2π f_c dt), each started at the first value)
   (``sensing.filter_order``, ``sensing.cutoff_hz``);
5. a delay: the controller sees the measurement of ``sensing.delay`` control steps ago (the
   first one until there is one that old).

The noise is drawn before the run from the run's seed on its own stream
(``SeedSequence([seed, STREAM])``), so a change of noise level never changes θ̂(0) (drawn from
``default_rng(seed)``) and a doubled σ doubles the very same draws. :class:`Sensing` carries the
settings and the memory between steps; the record keeps X and X̂ apart (``stack/layout.py``), and
scoring keeps using the true X.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from lbcl_mj._jit import jit

Array = np.ndarray
STREAM = 0x5E45  # the sensing noise's stream, beside the run's seed


class Sensing(NamedTuple):
    """A measurement model's settings and its memory between control steps."""

    active: bool  # False: X̂ = X (the default)
    noise: Array  # (K, 2n) noise on [q; q̇] per control step
    resolution: Array  # (n,) encoder step [rad or m]; 0: not quantized
    difference: bool  # q̇ by backward difference of the measured q
    dt: float  # control period [s]
    alpha: float  # low-pass coefficient of each section [-]
    order: int  # low-pass sections (0, 1, 2)
    delay: int  # [control steps]
    memory: Array  # (3, n): the previous measured q, the low-pass sections' outputs
    line: Array  # (delay + 1, 2n): the delay line (a ring)


def identity(n: int = 1) -> Sensing:
    """The exact measurement, X̂ = X."""
    return Sensing(
        False,
        np.zeros((1, 2 * n)),
        np.zeros(n),
        False,
        0.0,
        0.0,
        0,
        0,
        np.zeros((3, n)),
        np.zeros((1, 2 * n)),
    )


def sensing_for(sc, kinds: tuple[str, ...], steps: int, seed: int) -> Sensing:
    """The sensing of scenario ``sc`` for a plant whose joints are ``kinds`` ("hinge" or
    "slide"), for ``steps`` control steps, its noise drawn from ``seed``'s own stream."""
    cfg, n, dt = sc.sensing, len(kinds), sc.sim.control_dt
    if cfg == type(cfg)():
        return identity(n)
    rng = np.random.default_rng(np.random.SeedSequence([seed, STREAM]))
    noise = np.zeros((steps, 2 * n))
    noise[:, :n] = cfg.position_noise * rng.standard_normal((steps, n))
    noise[:, n:] = cfg.velocity_noise * rng.standard_normal((steps, n))
    turn = np.array([2 * math.pi if k == "hinge" else 1.0 for k in kinds])
    resolution = turn / cfg.counts if cfg.counts else np.zeros(n)
    alpha = 1.0 - math.exp(-2 * math.pi * cfg.cutoff_hz * dt) if cfg.filter_order else 0.0
    return Sensing(
        True,
        noise,
        resolution,
        cfg.velocity == "difference",
        dt,
        alpha,
        cfg.filter_order,
        cfg.delay,
        np.zeros((3, n)),
        np.zeros((cfg.delay + 1, 2 * n)),
    )


@jit
def measure(k: int, X: Array, s: Sensing) -> Array:
    """X̂ at control step k from the true X = [q; q̇] (2n,) (the module's steps 1–5)."""
    if not s.active:
        return X
    n = X.shape[0] // 2
    q = X[:n] + s.noise[k, :n]
    for j in range(n):
        if s.resolution[j] > 0.0:
            q[j] = math.floor(q[j] / s.resolution[j] + 0.5) * s.resolution[j]
    if s.difference:
        v = (q - s.memory[0]) / s.dt if k > 0 else np.zeros(n)
        s.memory[0] = q
    else:
        v = X[n:] + s.noise[k, n:]
    for i in range(s.order):
        if k == 0:
            s.memory[1 + i] = v
        else:
            s.memory[1 + i] += s.alpha * (v - s.memory[1 + i])
        v = s.memory[1 + i].copy()
    size = s.line.shape[0]
    s.line[k % size, :n], s.line[k % size, n:] = q, v
    return s.line[max(k - s.delay, 0) % size].copy()

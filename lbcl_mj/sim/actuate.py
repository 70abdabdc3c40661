"""What the motors apply: the seam between the controller's τ and MuJoCo's actuators.

By default the motors apply the commanded joint torque τ at once, exactly. The ``[actuation]``
section of a scenario (every option off by default, and then bit for bit the exact path)
models a real drive: a multiplicative torque noise τ ⊙ (1 + σ_τ ε), ε ~ N(0, 1) per joint and
step (``actuation.torque_noise``, a fraction of the command), then a delay — the motors apply
the command of ``actuation.delay`` control steps ago (zero torque until there is one) — and
the motors' limits again. The controller, the observer and the stack know only the command
(u); the record keeps the applied τ and the u it really is (M⁻¹ τ_applied) apart, and the
truth check and the observer's error use what was applied.

The noise is drawn before the run from the run's seed on its own stream
(``SeedSequence([seed, STREAM])``), independent of θ̂(0) and of the sensing noise.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from lbcl_mj._jit import jit

Array = np.ndarray
STREAM = 0xAC7  # the actuation noise's stream, beside the run's seed


class Actuation(NamedTuple):
    """A drive model's settings and its memory between control steps."""

    active: bool  # False: the command, at once
    noise: Array  # (K, n) multiplicative noise of the command per step (σ_τ ε)
    delay: int  # [control steps]
    line: Array  # (delay + 1, n): the commands not yet applied (a ring)


def exact(n: int = 1) -> Actuation:
    """The ideal drive: the command, at once."""
    return Actuation(False, np.zeros((1, n)), 0, np.zeros((1, n)))


def actuation_for(sc, n: int, steps: int, seed: int) -> Actuation:
    """The drive of scenario ``sc`` for n joints and ``steps`` control steps."""
    cfg = sc.actuation
    if cfg == type(cfg)():
        return exact(n)
    rng = np.random.default_rng(np.random.SeedSequence([seed, STREAM]))
    noise = cfg.torque_noise * rng.standard_normal((steps, n))
    return Actuation(True, noise, cfg.delay, np.zeros((cfg.delay + 1, n)))


@jit
def actuate(k: int, tau: Array, a: Actuation, tau_min: Array, tau_max: Array) -> Array:
    """The joint torque the motors apply at step k for the command ``tau`` (n,)."""
    if not a.active:
        return tau
    size = a.line.shape[0]
    a.line[k % size] = tau * (1.0 + a.noise[k])
    if k < a.delay:
        return np.zeros_like(tau)
    return np.minimum(np.maximum(a.line[(k - a.delay) % size], tau_min), tau_max)

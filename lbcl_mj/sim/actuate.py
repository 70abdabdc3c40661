"""What the motors apply: the seam between the controller's τ and MuJoCo's actuators.

By default the motors apply the commanded joint torque τ at once, exactly. The ``[actuation]``
section of a scenario (every option off by default, and then bit for bit the exact path)
models a real drive: a multiplicative torque noise τ ⊙ (1 + σ_τ ε), ε ~ N(0, 1) per joint and
step (``actuation.torque_noise``, a fraction of the command), then a delay — the motors apply
the command of ``actuation.delay`` control steps ago (zero torque until there is one) — and
the motors' limits again; optionally a torque ripple, τ ⊙ (1 + a sin(p q)) with the joint's
position q, a = ``actuation.ripple`` and p = ``actuation.ripple_periods`` per revolution (a
hinge) or per metre (a slide), before the limits. The controller, the observer and the stack
know only the command (u); the record keeps the applied τ and the u it really is
(M⁻¹ τ_applied) apart, and the truth check and the observer's error use what was applied.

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
    ripple: float  # a [fraction]
    wave: Array  # (n,) the ripple's angular rate in the joint's position [1/rad or 1/m]


def exact(n: int = 1) -> Actuation:
    """The ideal drive: the command, at once."""
    return Actuation(False, np.zeros((1, n)), 0, np.zeros((1, n)), 0.0, np.zeros(n))


def actuation_for(sc, kinds: tuple[str, ...], steps: int, seed: int) -> Actuation:
    """The drive of scenario ``sc`` for joints of ``kinds`` ("hinge", "slide") and ``steps``
    control steps."""
    cfg, n = sc.actuation, len(kinds)
    if cfg == type(cfg)():
        return exact(n)
    rng = np.random.default_rng(np.random.SeedSequence([seed, STREAM]))
    noise = cfg.torque_noise * rng.standard_normal((steps, n))
    per = np.array([1.0 if k == "hinge" else 2 * np.pi for k in kinds])  # periods → rate
    return Actuation(
        True,
        noise,
        cfg.delay,
        np.zeros((cfg.delay + 1, n)),
        cfg.ripple,
        cfg.ripple_periods * per,
    )


@jit
def actuate(k: int, tau: Array, q: Array, a: Actuation, tau_min: Array, tau_max: Array) -> Array:
    """The joint torque the motors apply at step k for the command ``tau`` (n,) at the joint
    positions ``q`` (n,) (the ripple's)."""
    if not a.active:
        return tau
    size = a.line.shape[0]
    a.line[k % size] = tau * (1.0 + a.noise[k])
    if k < a.delay:
        return np.zeros_like(tau)
    out = a.line[(k - a.delay) % size].copy()
    if a.ripple > 0.0:
        out = out * (1.0 + a.ripple * np.sin(a.wave * q))
    return np.minimum(np.maximum(out, tau_min), tau_max)

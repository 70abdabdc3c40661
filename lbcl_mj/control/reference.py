"""Reference trajectories x_d(t) with analytic ẋ_d, ẍ_d.

Every reference here is a per-joint sum of sines,
x_d,j(t) = c_j + Σ_m A_jm sin(ω_jm t + φ_jm). The paper's two (Sec. VI):
circular = 0.7[cos(πt/4); sin(πt/4)] (A = 0.7, φ = [π/2, 0]) and
sinusoid = [0.7 sin(πt/4); (π/4) sin(πt/4)] (both joints in phase, as printed).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from lbcl_mj._jit import jit

Array = np.ndarray


@dataclass(frozen=True)
class SumOfSines:
    """x_d,j(t) = offset_j + Σ_m amplitude_jm sin(omega_jm t + phase_jm); arrays (n, m)."""

    amplitude: Array  # [rad]
    omega: Array  # [rad/s]
    phase: Array  # [rad]
    offset: Array  # [rad], shape (n,)

    def __call__(self, t: float) -> tuple[Array, Array, Array]:
        """(x_d, ẋ_d, ẍ_d) at time t [s], in numpy: the compiled :func:`sines` is the control
        step's (inlined there); called from Python it would compile on its own first."""
        return getattr(sines, "py_func", sines)(t, *self.arrays())

    def arrays(self) -> tuple[Array, Array, Array, Array]:
        """(amplitude, omega, phase, offset) for compiled code."""
        return self.amplitude, self.omega, self.phase, self.offset


@jit
def sines(t: float, a: Array, omega: Array, phase: Array, offset: Array):
    """(x_d, ẋ_d, ẍ_d) of x_d,j(t) = offset_j + Σ_m a_jm sin(ω_jm t + φ_jm)."""
    arg = omega * t + phase
    s, c = np.sin(arg), np.cos(arg)
    return (
        offset + (a * s).sum(axis=1),
        (a * omega * c).sum(axis=1),
        -(a * omega**2 * s).sum(axis=1),
    )


def sum_of_sines(amplitude, omega, phase, offset) -> SumOfSines:
    """Build a :class:`SumOfSines` from per-joint values (a number, or one per component).

    ``omega`` and ``phase`` may also be one number for every joint; each joint's entries
    broadcast to the largest component count m; ``offset`` None is 0 for every joint.
    """
    amp = [np.atleast_1d(np.asarray(a, dtype=float)) for a in amplitude]
    n = len(amp)
    fields = [amp, *(_joints(v, n) for v in (omega, phase))]
    m = max(len(e) for f in fields for e in f)
    a, w, p = (np.stack([np.broadcast_to(e, (m,)) for e in f]) for f in fields)
    c = np.broadcast_to(np.asarray(0.0 if offset is None else offset, dtype=float), (n,)).copy()
    return SumOfSines(a, w, p, c)


def _joints(value, n: int) -> list[np.ndarray]:
    if np.ndim(value) == 0:
        return [np.atleast_1d(float(value))] * n
    return [np.atleast_1d(np.asarray(v, dtype=float)) for v in value]

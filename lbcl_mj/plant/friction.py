"""Smooth Coulomb friction τ_c(q̇) = F_c ⊙ tanh(q̇ / v_s), read from the MJCF.

MuJoCo's ``frictionloss`` is a soft constraint whose force depends on the applied torque, so
the dynamics would no longer be a function of (q, q̇) alone (docs/decisions.md, "The robot arm").
This smooth law keeps f a true C¹ function. Its parameters live in the model file as
``<custom><numeric name="coulomb_friction" data="F_c,1 … F_c,n"/>`` [N m] and
``<numeric name="coulomb_velocity" data="v_s"/>`` [rad/s], so one file feeds both MuJoCo and
the ground truth. Both are optional: a model without them has no Coulomb term (one without the
other is an error).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import mujoco
import numpy as np

from lbcl_mj.errors import ModelError

Array = np.ndarray
FRICTION_KEYS = ("coulomb_friction", "coulomb_velocity")


def coulomb_torque(F_c, qd, v_s):
    """τ_c = F_c tanh(q̇ / v_s): on arrays, on floats, and compiled inside MuJoCo's step."""
    return F_c * np.tanh(qd / v_s)


@dataclass(frozen=True)
class CoulombFriction:
    F_c: tuple[float, ...]  # Coulomb level per joint [N m]
    v_s: float  # tanh velocity scale [rad/s]

    def torque(self, qd: Array) -> Array:
        """τ_c(q̇) for q̇ of shape (n,) or (N, n)."""
        return coulomb_torque(np.asarray(self.F_c), np.asarray(qd), self.v_s)

    def torque_floats(self, qd) -> list[float]:
        """τ_c(q̇) on floats (inside the physics step)."""
        return [
            float(coulomb_torque(F, float(v), self.v_s)) for F, v in zip(self.F_c, qd, strict=True)
        ]


def _numeric(model: mujoco.MjModel, name: str, path: str | Path) -> Array:
    try:
        return np.asarray(model.numeric(name).data, dtype=float)
    except KeyError:
        raise ModelError(
            f'{path}: friction parameter missing: <custom><numeric name="{name}" .../>'
        ) from None


def read_friction(model: mujoco.MjModel, path: str | Path) -> CoulombFriction | None:
    """The smooth-Coulomb parameters of ``model``, or None when it has neither numeric."""
    present = [k for k in FRICTION_KEYS if _has_numeric(model, k)]
    if not present:
        return None
    if len(present) == 1:
        missing = next(k for k in FRICTION_KEYS if k not in present)
        raise ModelError(
            f'{path}: friction parameter missing: <custom><numeric name="{missing}" '
            f"…/> (the model gives {present[0]!r}; give both or neither)"
        )
    F_c = _numeric(model, FRICTION_KEYS[0], path)
    v_s = _numeric(model, FRICTION_KEYS[1], path)
    if F_c.shape != (model.nv,) or np.any(F_c < 0):
        raise ModelError(
            f"{path}: numeric 'coulomb_friction' must hold {model.nv} values ≥ 0 (one per "
            f"joint), got {F_c.tolist()}"
        )
    if v_s.shape != (1,) or not v_s[0] > 0:
        raise ModelError(
            f"{path}: numeric 'coulomb_velocity' must be one value > 0, got {v_s.tolist()}"
        )
    return CoulombFriction(tuple(float(x) for x in F_c), float(v_s[0]))


def _has_numeric(model: mujoco.MjModel, name: str) -> bool:
    try:
        model.numeric(name)
    except KeyError:
        return False
    return True

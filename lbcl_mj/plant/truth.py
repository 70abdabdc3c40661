"""Ground truth for the arm from Pinocchio, built from the same MJCF as the MuJoCo plant.

f(q, q̇) = −M(q)⁻¹ (C(q, q̇) q̇ + g(q) + D q̇ + τ_c(q̇)) — the drift the theory needs once the
input map τ = M(q)·u makes ẍ = f + u (READING.md, "The robot arm"). It is exactly Pinocchio's
ABA with joint torque −D q̇ − τ_c(q̇) (ABA ignores the model's damping, so it is passed in).
Two parser gaps are closed here: Pinocchio ignores ``<option gravity>`` (copied from MuJoCo)
and does not follow ``<include>`` (the file is flattened by MuJoCo's ``MjSpec`` first).
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

import mujoco
import numpy as np
import pinocchio as pin

from lbcl_mj.errors import ModelError
from lbcl_mj.plant.friction import CoulombFriction, read_friction
from lbcl_mj.plant.mujoco_plant import load_model
from lbcl_mj.plant.native_force import NativeForce

Array = np.ndarray


def pinocchio_model(path: str | Path, mj_model: mujoco.MjModel | None = None) -> pin.Model:
    """Pinocchio model of an MJCF file (includes resolved), with MuJoCo's gravity."""
    path = Path(path)
    mj_model = mj_model or load_model(path)
    xml = mujoco.MjSpec.from_file(str(path)).to_xml()
    fd, tmp = tempfile.mkstemp(suffix=".xml")
    try:
        with os.fdopen(fd, "w") as fh:
            fh.write(xml)
        model = pin.buildModelFromMJCF(tmp)
    except (ValueError, RuntimeError) as exc:
        raise ModelError(f"{path}: Pinocchio cannot read it: {exc}") from None
    finally:
        os.unlink(tmp)
    if model.nv != mj_model.nv:
        raise ModelError(
            f"{path}: Pinocchio sees {model.nv} joints, MuJoCo {mj_model.nv} "
            "(Pinocchio reads one body tree: put every joint in one chain)"
        )
    model.gravity.linear = np.array(mj_model.opt.gravity, dtype=float)
    return model


class ArmTruth:
    """f(X) of an MJCF arm, evaluated by Pinocchio, for one state or a batch."""

    def __init__(self, path: str | Path) -> None:
        self.path = Path(path)
        self.mj_model = load_model(self.path)
        self.friction: CoulombFriction = read_friction(self.mj_model, self.path)
        self.model = pinocchio_model(self.path, self.mj_model)
        self.data = self.model.createData()
        self.n = self.model.nv
        self.damping = np.array(self.model.damping, dtype=float)  # D [N m s/rad]
        fr = self.friction
        self.native = NativeForce("coulomb", (fr.v_s, *fr.F_c))  # −τ_c inside MuJoCo's step

    def passive_torque(self, qd: Array) -> Array:
        """D q̇ + τ_c(q̇): the joint friction the arm's f contains."""
        return self.damping * qd + self.friction.torque(qd)

    def f_one(self, q: Array, qd: Array) -> Array:
        """f(q, q̇) = ABA(q, q̇, −D q̇ − τ_c(q̇))."""
        return np.array(pin.aba(self.model, self.data, q, qd, -self.passive_torque(qd)))

    def __call__(self, X: Array) -> Array:
        """f(X) for X = [q; q̇] of shape (N, 2n); returns (N, n)."""
        X = np.asarray(X, dtype=float)
        n = self.n
        return np.stack([self.f_one(x[:n], x[n:]) for x in X]) if len(X) else np.zeros((0, n))

    def force(self, q: Array, qd: Array) -> list[float]:
        """Generalized force MuJoCo adds each physics step: −τ_c(q̇) (the damping is MuJoCo's)."""
        return [-t for t in self.friction.torque_floats(qd)]

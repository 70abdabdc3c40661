"""Ground truth f(X) of a plant: the paper's drifts (:class:`PaperDrift`), and an arm's from
Pinocchio (:class:`ArmTruth`), built from the same MJCF as the MuJoCo plant.

Each truth evaluates f on a batch of states (``truth(X)``), says whether lbcl-mj must add a
generalized force to MuJoCo's step (``adds_force``) and gives it (``force``, from Python;
``native``, the same inside MuJoCo's step, or None when it comes from Python), and its joint
count ``n``.

For an arm:

f(q, q̇) = −M(q)⁻¹ (C(q, q̇) q̇ + g(q) + D q̇ + K (q − q_s) + τ_c(q̇)) — the drift the theory needs
once the input map τ = M(q)·u makes ẍ = f + u (docs/decisions.md, "The robot arm"). It is exactly
Pinocchio's ABA with the joint torque −(D q̇ + K (q − q_s) + τ_c(q̇)): ABA ignores the model's
damping and knows no springs, so the passive torque is passed in (D, K and the spring origin
q_s = ``qpos_spring`` from MuJoCo, which has applied the file's angle units; τ_c the optional
smooth Coulomb friction).

Pinocchio reads the kinematic tree (joint placements and axes) from the file itself. Gaps of
its MJCF parser are closed here: it ignores ``<option gravity>`` (copied from MuJoCo, zero when
gravity is disabled) and ``<include>`` (inlined here, every attribute's text kept — MuJoCo's
``MjSpec.to_xml`` would round every number to 6 digits); and the inertial parameters it uses
are MuJoCo's compiled ones (mass, centre of mass, inertia tensor of every body, jointless child
bodies merged into their parent; armature; damping), so MuJoCo's own processing of the file —
diagonalising a ``fullinertia``, inertia from geoms — cannot make the truth differ from the
plant. At load, M(q) and the bias C q̇ + g are compared with MuJoCo's at a few states inside the
joint ranges: a disagreement is an error, never a silent wrong truth.
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

import mujoco
import numpy as np
import pinocchio as pin

from lbcl_mj.errors import ConfigError, ModelError, one_line
from lbcl_mj.plant.friction import CoulombFriction
from lbcl_mj.plant.intake import ArmInfo
from lbcl_mj.plant.mjcf import flatten
from lbcl_mj.plant.mujoco_plant import Compiled, compile_model, load_model
from lbcl_mj.plant.native_force import NativeForce
from lbcl_mj.plant.paper_dynamics import DRIFTS

Array = np.ndarray
AGREE_TOL = 1e-9  # Pinocchio vs MuJoCo, M(q) and bias, relative to their size [-]


def pinocchio_model(path: str | Path, mj_model: mujoco.MjModel | None = None) -> pin.Model:
    """Pinocchio model of an MJCF file (includes resolved), with MuJoCo's gravity and MuJoCo's
    compiled inertial parameters (module docstring)."""
    path = Path(path)
    mj_model = mj_model or load_model(path)
    fd, tmp = tempfile.mkstemp(suffix=".xml")
    try:
        with os.fdopen(fd, "w") as fh:
            fh.write(flatten(path))
        model = pin.buildModelFromMJCF(tmp)
    except (ValueError, RuntimeError) as exc:
        raise ModelError(f"{path}: Pinocchio cannot read it: {one_line(exc)}") from None
    finally:
        os.unlink(tmp)
    if model.nv != mj_model.nv:
        raise ModelError(f"{path}: Pinocchio sees {model.nv} joints, MuJoCo {mj_model.nv}")
    off = mj_model.opt.disableflags & int(mujoco.mjtDisableBit.mjDSBL_GRAVITY)
    model.gravity.linear = np.zeros(3) if off else np.array(mj_model.opt.gravity, dtype=float)
    _adopt_inertias(model, mj_model)
    return model


def _body_inertia(m: mujoco.MjModel, b: int) -> pin.Inertia:
    """Body b's compiled inertia, in its own frame."""
    R = np.zeros(9)
    mujoco.mju_quat2Mat(R, m.body_iquat[b])
    R = R.reshape(3, 3)
    return pin.Inertia(
        float(m.body_mass[b]), m.body_ipos[b].copy(), R @ np.diag(m.body_inertia[b]) @ R.T
    )


def _pose_in(m: mujoco.MjModel, k: int, b: int) -> pin.SE3:
    """Body k's frame in the frame of its ancestor b (bodies welded: no joint between)."""
    pose = pin.SE3.Identity()
    while k != b:
        R = np.zeros(9)
        mujoco.mju_quat2Mat(R, m.body_quat[k])
        pose = pin.SE3(R.reshape(3, 3), m.body_pos[k].copy()) * pose
        k = int(m.body_parentid[k])
    return pose


def _adopt_inertias(model: pin.Model, m: mujoco.MjModel) -> None:
    """Each joint's inertia := MuJoCo's body with that joint plus the jointless bodies welded
    below it, in the joint's frame; armature and damping := MuJoCo's (dof order = joint order)."""
    for j in range(1, model.njoints):
        b = int(m.jnt_bodyid[j - 1])
        total = pin.Inertia.Zero()
        for k in np.flatnonzero(m.body_weldid == b):
            total += _pose_in(m, int(k), b).act(_body_inertia(m, int(k)))
        offset = pin.SE3(np.eye(3), -m.jnt_pos[j - 1])  # joint frame at the joint's position
        model.inertias[j] = offset.act(total)
    model.armature = m.dof_armature.copy()
    model.damping = m.dof_damping.copy()


def sample_states(info: ArmInfo, count: int, rng: np.random.Generator, qd_max: float):
    """(q, q̇) uniform inside the joint ranges less their limit margins (±π rad or ±1 m where
    unlimited), |q̇| ≤ qd_max."""
    wide = np.array([np.pi if k == "hinge" else 1.0 for k in info.kinds])
    lo = np.where(info.limited, info.ranges[:, 0] + info.margins, -wide)
    hi = np.where(info.limited, info.ranges[:, 1] - info.margins, wide)
    return rng.uniform(lo, hi, (count, info.n)), rng.uniform(-qd_max, qd_max, (count, info.n))


class PaperDrift:
    """A named paper drift, as a batched truth f(X) and as a per-step generalized force."""

    def __init__(self, name: str) -> None:
        if name not in DRIFTS:
            raise ConfigError(f"unknown drift {name!r}; expected one of {sorted(DRIFTS)}")
        self.name = name
        self.n = 2
        self.adds_force = True  # the drift itself
        self._f = DRIFTS[name]
        self.native = NativeForce(name)  # the same f, inside MuJoCo's step

    def __call__(self, X: Array) -> Array:
        """f(X) for X = [x; ẋ] of shape (N, 4); returns (N, 2)."""
        X = np.asarray(X, dtype=float)
        a, b = self._f(X[:, 0], X[:, 1], X[:, 2], X[:, 3])
        return np.stack([np.broadcast_to(a, X.shape[:1]), np.broadcast_to(b, X.shape[:1])], 1)

    def force(self, q: Array, v: Array) -> tuple[float, float]:
        """f(q, q̇) at one state, on floats (used inside the physics step)."""
        return self._f(float(q[0]), float(q[1]), float(v[0]), float(v[1]))


class ArmTruth:
    """f(X) of an MJCF arm, evaluated by Pinocchio, for one state or a batch."""

    def __init__(self, source: str | Path | Compiled) -> None:
        compiled = source if isinstance(source, Compiled) else compile_model(source)
        self.path = compiled.path
        self.mj_model = compiled.model
        self.info: ArmInfo = compiled.info
        self.friction: CoulombFriction | None = compiled.friction
        self.model = pinocchio_model(self.path, self.mj_model)
        self.data = self.model.createData()
        self.n = self.model.nv
        self.damping = np.array(self.model.damping, dtype=float)  # D [N m s/rad]
        self.stiffness = self.mj_model.jnt_stiffness.copy()  # K [N m/rad]
        self.spring_origin = self.mj_model.qpos_spring.copy()  # q_s [rad]
        fr = self.friction
        self.adds_force = fr is not None  # −τ_c; MuJoCo applies D and K itself
        self.native = None if fr is None else NativeForce("coulomb", (fr.v_s, *fr.F_c))
        self._check_agreement()

    def passive_torque(self, q: Array, qd: Array) -> Array:
        """D q̇ + K (q − q_s) + τ_c(q̇): the joint's own passive torque, part of f."""
        tau = self.damping * qd + self.stiffness * (q - self.spring_origin)
        return tau if self.friction is None else tau + self.friction.torque(qd)

    def f_one(self, q: Array, qd: Array) -> Array:
        """f(q, q̇) at one state (:meth:`__call__`)."""
        return self(np.concatenate((q, qd))[None])[0]

    def __call__(self, X: Array) -> Array:
        """f(X) = ABA(q, q̇, −(D q̇ + K (q − q_s) + τ_c(q̇))) for X = [q; q̇] of shape (N, 2n);
        returns (N, n). One Pinocchio call per state, the passive torques of all at once."""
        X = np.asarray(X, dtype=float)
        n = self.n
        q, qd = X[:, :n], X[:, n:]
        tau = -self.passive_torque(q, qd)
        out = np.empty((len(X), n))
        for k in range(len(X)):
            out[k] = pin.aba(self.model, self.data, q[k], qd[k], tau[k])
        return out

    def force(self, q: Array, qd: Array) -> list[float]:
        """Generalized force lbcl-mj adds each physics step: −τ_c(q̇) (MuJoCo applies D and K)."""
        return [0.0] * self.n if self.friction is None else (-self.friction.torque(qd)).tolist()

    def _check_agreement(self, states: int = 5) -> None:
        """M(q) and C q̇ + g of Pinocchio equal MuJoCo's (armature included)."""
        m, d = self.mj_model, mujoco.MjData(self.mj_model)
        M = np.zeros((self.n, self.n))
        for q, qd in zip(
            *sample_states(self.info, states, np.random.default_rng(0), 1.0), strict=True
        ):
            d.qpos[:], d.qvel[:] = q, qd
            mujoco.mj_forward(m, d)
            mujoco.mj_fullM(m, d, M)
            Mp = pin.crba(self.model, self.data, q)
            Mp = np.triu(Mp) + np.triu(Mp, 1).T
            bias = pin.rnea(self.model, self.data, q, qd, np.zeros(self.n))
            for what, a, b in (("M(q)", M, Mp), ("C(q, q̇)q̇ + g(q)", d.qfrc_bias, bias)):
                scale = max(1.0, float(np.abs(a).max()))
                if np.abs(a - b).max() > AGREE_TOL * scale:
                    raise ModelError(
                        f"{self.path}: Pinocchio's {what} differs from MuJoCo's by "
                        f"{np.abs(a - b).max():.3g} at q = {np.round(q, 3).tolist()}: the "
                        "parser reads this model differently, so its truth cannot be trusted"
                    )

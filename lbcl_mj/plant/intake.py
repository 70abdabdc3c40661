"""Model intake: what an arm's MJCF must be for ẍ = f(x, ẋ) + u to hold, checked at load.

The theory scores a learned f̂ against the true f(q, q̇) = −M⁻¹(C q̇ + g + D q̇ + K(q − q_s) + τ_c),
which Pinocchio computes from the same file (``truth.py``). That is the plant's whole
acceleration only if nothing else acts, so the intake accepts, and says what it found:

- n ≥ 1 hinge or slide joints in one body tree (Pinocchio's parser reads one root);
- exactly one ``<motor>`` per joint, in any order, with any nonzero gear: joint torque
  τ_j = gear · ctrl, limits ``ctrlrange`` (∩ ``forcerange``) · gear;
- passive forces the truth includes: armature, damping, joint springs (``stiffness`` about
  ``springref``), and the smooth Coulomb friction of the ``coulomb_friction`` /
  ``coulomb_velocity`` numerics (optional: absent means no Coulomb term);
- joint limits: the truth holds inside ``jnt_range`` (references must stay inside; a run that
  reaches a limit shows it in its truth residual).

and refuses — every problem of a model in one message, each element named by its name or,
unnamed, by its place (``geom 3 of body 'link5'``), each with the line that fixes it:
multi-DOF joints, unactuated joints, joints with two motors, motors whose ctrlrange excludes 0
or is their joint's position range, actuators that are not motors or do not drive a joint,
``frictionloss``, contacts that can occur (geom pairs MuJoCo would test), tendons, equality
constraints, explicit contact pairs, flexes, plugins, gravity compensation, fluid forces, and
disabled springs, dampers or actuation. Disabled gravity is honoured (the truth then has none).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import mujoco
import numpy as np

from lbcl_mj.errors import ModelError

Array = np.ndarray
JOINT_KINDS = {int(mujoco.mjtJoint.mjJNT_HINGE): "hinge", int(mujoco.mjtJoint.mjJNT_SLIDE): "slide"}
INTEGRATORS = {
    "Euler": mujoco.mjtIntegrator.mjINT_EULER,
    "RK4": mujoco.mjtIntegrator.mjINT_RK4,
    "implicit": mujoco.mjtIntegrator.mjINT_IMPLICIT,
    "implicitfast": mujoco.mjtIntegrator.mjINT_IMPLICITFAST,
}  # MJCF name → enum
_OBJ = mujoco.mjtObj


@dataclass(frozen=True)
class ArmInfo:
    """What the intake found (joint order = MuJoCo's dof order)."""

    n: int
    joints: tuple[str, ...]
    kinds: tuple[str, ...]  # "hinge" | "slide"
    limited: Array  # (n,) bool
    ranges: Array  # (n, 2) [rad or m]; ±inf where unlimited
    margins: Array  # (n,) jnt_margin: a limit acts this far inside its range [rad or m]
    act_joint: Array  # (n_u,) joint of each actuator
    gear: Array  # (n_u,)
    tau_min: Array  # (n,) joint-torque limits [N m or N]
    tau_max: Array
    stiffness: Array  # (n,) [N m/rad or N/m]
    timestep: float  # the file's physics step [s]
    integrator: str  # the file's integrator (MJCF name)


def name_of(model: mujoco.MjModel, kind: _OBJ, i: int) -> str:
    return mujoco.mj_id2name(model, kind, i) or f"#{i}"


_WORDS = {
    _OBJ.mjOBJ_JOINT: "joint",
    _OBJ.mjOBJ_GEOM: "geom",
    _OBJ.mjOBJ_BODY: "body",
    _OBJ.mjOBJ_ACTUATOR: "actuator",
    _OBJ.mjOBJ_TENDON: "tendon",
    _OBJ.mjOBJ_EQUALITY: "equality constraint",
    _OBJ.mjOBJ_PAIR: "explicit contact <pair>",
    _OBJ.mjOBJ_FLEX: "flex",
}


def label(model: mujoco.MjModel, kind: _OBJ, i: int) -> str:
    """An element as a message names it: by its name (``joint 'elbow'``), or, unnamed, by its
    place (``geom 3 of body 'link5'``, ``actuator 2 on joint 'elbow'``, ``tendon 0``)."""
    word = _WORDS.get(kind, "element")
    name = mujoco.mj_id2name(model, kind, i)
    if name:
        return f"{word} '{name}'"
    if kind == _OBJ.mjOBJ_GEOM:
        return f"geom {i} of body '{name_of(model, _OBJ.mjOBJ_BODY, int(model.geom_bodyid[i]))}'"
    if kind == _OBJ.mjOBJ_JOINT:
        return f"joint {i} of body '{name_of(model, _OBJ.mjOBJ_BODY, int(model.jnt_bodyid[i]))}'"
    if kind == _OBJ.mjOBJ_ACTUATOR and model.actuator_trntype[i] == mujoco.mjtTrn.mjTRN_JOINT:
        joint = label(model, _OBJ.mjOBJ_JOINT, int(model.actuator_trnid[i, 0]))
        return f"actuator {i} on {joint}"
    return f"{word} {i}"


class Problems(list):
    """Every refusable element of a model, collected in one pass, raised once."""

    def raise_if_any(self, path: Path) -> None:
        if len(self) == 1:
            raise ModelError(f"{path}: {self[0]}")
        if self:
            listed = "; ".join(f"({i}) {p}" for i, p in enumerate(self, 1))
            raise ModelError(f"{path}: {len(self)} problems, all to fix: {listed}")


def _check_elements(m: mujoco.MjModel, out: Problems) -> None:
    """Elements whose forces the truth cannot know."""
    for count, obj in (
        (m.ntendon, _OBJ.mjOBJ_TENDON),
        (m.neq, _OBJ.mjOBJ_EQUALITY),
        (m.npair, _OBJ.mjOBJ_PAIR),
        (m.nflex, _OBJ.mjOBJ_FLEX),
    ):
        for i in range(count):
            out.append(
                f"{label(m, obj, i)} is not supported: its forces are not part of the "
                "rigid-body truth f(q, q̇); remove it (with the gripper or prop it serves)"
            )
    if m.nplugin:
        out.append("engine plugins are not supported (their forces are not in the truth)")
    for b in np.flatnonzero(m.body_gravcomp != 0):
        out.append(
            f"{label(m, _OBJ.mjOBJ_BODY, int(b))} has gravcomp: gravity compensation is a "
            'force the truth does not know; set gravcomp="0"'
        )
    if m.opt.density or m.opt.viscosity or np.any(m.opt.wind):
        out.append("<option density/viscosity/wind>: fluid forces are not in the truth")
    for flag in ("mjDSBL_SPRING", "mjDSBL_DAMPER", "mjDSBL_ACTUATION"):
        if m.opt.disableflags & int(getattr(mujoco.mjtDisableBit, flag)):
            what = flag[6:].lower()
            out.append(
                f"<option><flag {what}='disable'/>: lbcl-mj needs {what} forces on "
                "(the truth and the passive-force callback assume them)"
            )


def _check_joints(m: mujoco.MjModel, out: Problems) -> None:
    for j in range(m.njnt):
        if int(m.jnt_type[j]) not in JOINT_KINDS:
            kind = mujoco.mjtJoint(int(m.jnt_type[j])).name[6:].lower()
            out.append(
                f"{label(m, _OBJ.mjOBJ_JOINT, j)} is a {kind} joint (multi-DOF): only 1-DOF "
                "hinge and slide joints are supported (a free body is a prop: remove it)"
            )
    dry = [j for j in range(m.njnt) if m.dof_frictionloss[m.jnt_dofadr[j]] > 0]
    if dry:
        values = " ".join(f"{m.dof_frictionloss[m.jnt_dofadr[j]]:g}" for j in range(m.njnt))
        for j in dry:
            out.append(
                f"{label(m, _OBJ.mjOBJ_JOINT, j)} has frictionloss: MuJoCo's dry friction is "
                "a constraint whose force depends on the applied torque; use the smooth "
                f'Coulomb numerics instead: frictionloss="0" and <custom><numeric '
                f'name="coulomb_friction" data="{values}"/><numeric name="coulomb_velocity" '
                'data="0.05"/></custom>'
            )
    roots = [b for b in range(1, m.nbody) if m.body_parentid[b] == 0 and _has_joint(m, b)]
    if len(roots) > 1:
        a, b = (name_of(m, _OBJ.mjOBJ_BODY, r) for r in roots[:2])
        out.append(
            f"bodies '{a}' and '{b}' start two separate chains from the world: "
            "Pinocchio's parser reads only one body tree; put every joint in one "
            f"chain, or remove '{b}' if it is a prop or a target"
        )
    first = next((b for b in range(1, m.nbody) if m.body_parentid[b] == 0), None)
    if roots and first is not None and first not in roots:
        out.append(
            f"body '{name_of(m, _OBJ.mjOBJ_BODY, first)}', the world's first body, holds no "
            "joint: Pinocchio's parser reads only the world's first body tree, so the truth "
            f"would have no joints; move '{name_of(m, _OBJ.mjOBJ_BODY, roots[0])}' first, or "
            "remove the static body (lbcl-mj adapt does)"
        )
    if m.njnt == 0:
        out.append("the model has no joints")


def _has_joint(m: mujoco.MjModel, root: int) -> bool:
    """Whether the subtree of ``root`` holds a joint."""
    return any(m.body_rootid[m.jnt_bodyid[j]] == root for j in range(m.njnt))


def _motor_line(m: mujoco.MjModel, a: int, j: int) -> str:
    """The <motor> line that replaces actuator a on joint j, with the torque limit the file
    states (the actuator's forcerange, else the joint's actuatorfrcrange), if any."""
    joint = mujoco.mj_id2name(m, _OBJ.mjOBJ_JOINT, j) or f"JOINT{j}"
    if m.actuator_forcelimited[a]:
        lo, hi = m.actuator_forcerange[a]
    elif m.jnt_actfrclimited[j]:
        lo, hi = m.jnt_actfrcrange[j]
    else:
        return f'<motor joint="{joint}" ctrlrange="-T T"/> (the file states no torque limit T)'
    return f'<motor joint="{joint}" ctrlrange="{lo:g} {hi:g}"/>'


def _actuation(m: mujoco.MjModel, out: Problems) -> tuple[Array, Array]:
    """(joint of each actuator, gear); every joint exactly one motor."""
    owners: dict[int, int] = {}
    for a in range(m.nu):
        name = label(m, _OBJ.mjOBJ_ACTUATOR, a)
        if m.actuator_trntype[a] != mujoco.mjtTrn.mjTRN_JOINT:
            out.append(
                f"{name} does not drive a joint (its transmission is "
                f"{mujoco.mjtTrn(int(m.actuator_trntype[a])).name}); remove it"
            )
            continue
        j = int(m.actuator_trnid[a, 0])
        motor = (
            m.actuator_dyntype[a] == 0
            and m.actuator_gaintype[a] == 0
            and m.actuator_biastype[a] == 0
            and m.actuator_gainprm[a, 0] == 1.0
        )
        if not motor:
            out.append(
                f"{name} is not a <motor> (a position, velocity or general actuator adds its "
                f"own dynamics to the plant); replace it with {_motor_line(m, a, j)}"
            )
        elif m.actuator_ctrllimited[a]:
            lo, hi = m.actuator_ctrlrange[a]
            if not lo <= 0 <= hi:
                out.append(
                    f"{name}'s ctrlrange [{lo:g}, {hi:g}] excludes 0: a motor that can never "
                    "apply zero torque — a position range taken for a torque limit? State "
                    "the joint's torque limit"
                )
            elif m.jnt_limited[j] and np.allclose([lo, hi], m.jnt_range[j]):
                out.append(
                    f"{name}'s ctrlrange [{lo:g}, {hi:g}] is its joint's position range: a "
                    "servo's range taken for a torque limit? State the joint's torque limit"
                )
        if m.actuator_gear[a, 0] == 0:
            out.append(f"{name} has gear 0")
        if j in owners:
            other = label(m, _OBJ.mjOBJ_ACTUATOR, owners[j])
            out.append(
                f"{label(m, _OBJ.mjOBJ_JOINT, j)} has two motors ({other}, {name}): one per joint"
            )
        owners[j] = a
    for j in range(m.njnt):
        if j not in owners and int(m.jnt_type[j]) in JOINT_KINDS:
            joint = mujoco.mj_id2name(m, _OBJ.mjOBJ_JOINT, j) or f"JOINT{j}"
            out.append(
                f"{label(m, _OBJ.mjOBJ_JOINT, j)} has no actuator: every joint needs one "
                f'<motor> (an unactuated joint is not ẍ = f + u); add <motor joint="{joint}" '
                'ctrlrange="-T T"/>, or remove the subtree it is in (a gripper\'s finger)'
            )
    return m.actuator_trnid[:, 0].astype(np.int64), m.actuator_gear[:, 0].copy()


def torque_limits(m: mujoco.MjModel) -> tuple[Array, Array]:
    """Joint-torque limits in joint order: gear · (ctrlrange ∩ forcerange) of each motor."""
    lo, hi = np.full(m.nv, -np.inf), np.full(m.nv, np.inf)
    for a in range(m.nu):
        c_lo, c_hi = -np.inf, np.inf
        if m.actuator_ctrllimited[a]:
            c_lo, c_hi = m.actuator_ctrlrange[a]
        if m.actuator_forcelimited[a]:  # a motor's force is ctrl (gain 1)
            c_lo, c_hi = (
                max(c_lo, m.actuator_forcerange[a, 0]),
                min(c_hi, m.actuator_forcerange[a, 1]),
            )
        j, g = int(m.actuator_trnid[a, 0]), float(m.actuator_gear[a, 0])
        lo[j], hi[j] = sorted((g * c_lo, g * c_hi))
    return lo, hi


def contact_pairs(m: mujoco.MjModel) -> list[tuple[int, int]]:
    """Geom pairs MuJoCo's collision detection would test (contype/conaffinity, same or
    parent-child weld bodies filtered, <exclude>), unless contacts are disabled. Only geoms
    that can collide at all are paired (a model's thousands of visual geoms cost nothing), and
    the pairs are tested in arrays, not one by one."""
    off = int(mujoco.mjtDisableBit.mjDSBL_CONTACT) | int(mujoco.mjtDisableBit.mjDSBL_CONSTRAINT)
    if m.opt.disableflags & off:
        return []
    live = np.flatnonzero((m.geom_contype != 0) | (m.geom_conaffinity != 0))
    if len(live) < 2:
        return []
    g1, g2 = np.triu_indices(len(live), k=1)
    g1, g2 = live[g1], live[g2]
    ct, ca = m.geom_contype, m.geom_conaffinity
    ok = ((ct[g1] & ca[g2]) != 0) | ((ct[g2] & ca[g1]) != 0)
    b1, b2 = m.geom_bodyid[g1], m.geom_bodyid[g2]
    w1, w2 = m.body_weldid[b1], m.body_weldid[b2]
    ok &= w1 != w2
    if not m.opt.disableflags & int(mujoco.mjtDisableBit.mjDSBL_FILTERPARENT):
        p1, p2 = m.body_weldid[m.body_parentid[w1]], m.body_weldid[m.body_parentid[w2]]
        ok &= ~((w1 != 0) & (w2 != 0) & ((w1 == p2) | (w2 == p1)))
    if len(m.exclude_signature):
        signature = (np.minimum(b1, b2).astype(np.int64) << 16) + np.maximum(b1, b2)
        ok &= ~np.isin(signature, m.exclude_signature.astype(np.int64))
    return [(int(a), int(b)) for a, b in zip(g1[ok], g2[ok], strict=True)]


def _check_contacts(m: mujoco.MjModel, out: Problems) -> None:
    pairs = contact_pairs(m)
    if pairs:
        g1, g2 = pairs[0]
        a, b = (label(m, _OBJ.mjOBJ_GEOM, g) for g in (g1, g2))
        more = f" (and {len(pairs) - 1} more pairs)" if len(pairs) > 1 else ""
        out.append(
            f"{a} and {b} can collide{more}: contact forces are not in the "
            "truth. Set contype/conaffinity to 0, add an <exclude>, or "
            "<option><flag contact='disable'/></option>"
        )


def inspect_arm(m: mujoco.MjModel, path: str | Path) -> ArmInfo:
    """Check a compiled model against the list above; return what was found."""
    path, problems = Path(path), Problems()
    _check_elements(m, problems)
    _check_joints(m, problems)
    act_joint, gear = _actuation(m, problems)
    _check_contacts(m, problems)
    problems.raise_if_any(path)  # every problem at once
    lo, hi = torque_limits(m)
    limits_on = not m.opt.disableflags & int(mujoco.mjtDisableBit.mjDSBL_LIMIT)
    limited = m.jnt_limited.astype(bool) & limits_on
    ranges = np.where(limited[:, None], m.jnt_range, [-np.inf, np.inf])
    return ArmInfo(
        n=m.nv,
        joints=tuple(name_of(m, _OBJ.mjOBJ_JOINT, j) for j in range(m.njnt)),
        kinds=tuple(JOINT_KINDS[int(t)] for t in m.jnt_type),
        limited=limited,
        ranges=ranges,
        margins=m.jnt_margin.copy(),
        act_joint=act_joint,
        gear=gear,
        tau_min=lo,
        tau_max=hi,
        stiffness=m.jnt_stiffness.copy(),
        timestep=float(m.opt.timestep),
        integrator=next(k for k, v in INTEGRATORS.items() if int(v) == int(m.opt.integrator)),
    )

"""``lbcl-mj adapt``: a scoreable arm from a published one — every change made, one line each.

A published arm (MuJoCo Menagerie and the like) is built to be simulated, not to be the
unknown f of ẍ = f + u: position servos, a gripper with tendons and equality constraints,
props and targets, contacts, dry friction. :func:`adapt` edits the model with MjSpec:

- the **chain**: the joints given (``joints``), else every hinge or slide joint driven by an
  actuator of its own and not coupled by a tendon or an equality constraint;
- every **body that carries a joint off the chain** (a gripper's finger, a free prop), with its
  subtree, is removed with what refers to it, or, with ``keep_mass``, welded (its joints
  deleted, its mass kept); a jointless body between (a hand) stays, welded, with its mass;
- **tendons, equality constraints, sensors, keyframes** and actuators not on a chain joint are
  removed (they refer to what was removed, or are not part of the plant);
- every actuator on a chain joint becomes a ``<motor>`` (gear kept), its ctrlrange the joint's
  ``actuatorfrcrange`` or the actuator's ``forcerange`` — or ``torque_limit`` where the file
  states none (a warning otherwise: the motor is then unlimited);
- **contacts** are disabled; ``frictionloss`` becomes the smooth Coulomb numerics with the same
  values (v_s = 0.05 rad/s); ``gravcomp`` is set to 0;
- meshes are kept by reference (``meshdir`` made absolute, so the output works beside or away
  from the original's assets); the file's timestep and integrator are kept.

The output is written with ``MjSpec.to_xml`` (which writes numbers to 6 significant digits:
the truth reads the written file itself, so truth and plant still agree).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import mujoco
import numpy as np

from lbcl_mj.errors import ModelError, one_line

V_S = 0.05  # the Coulomb numerics' tanh width for converted frictionloss [rad/s]
_JNT = mujoco.mjtJoint
_OBJ = mujoco.mjtObj


@dataclass(frozen=True)
class Adapted:
    xml: str  # the scoreable model
    changes: tuple[str, ...]  # every change, one line each
    warnings: tuple[str, ...]


def _chain(m: mujoco.MjModel, names: list[str] | None) -> set[int]:
    """The chain's joint ids (module docstring)."""
    if names:
        ids = {mujoco.mj_name2id(m, _OBJ.mjOBJ_JOINT, n): n for n in names}
        missing = [n for i, n in ids.items() if i < 0]
        if missing:
            raise ModelError(f"--joints: no joint named {missing[0]!r} in the model")
        return set(ids)
    coupled = set()
    for t in range(m.ntendon):
        for w in range(m.tendon_adr[t], m.tendon_adr[t] + m.tendon_num[t]):
            if m.wrap_type[w] == mujoco.mjtWrap.mjWRAP_JOINT:
                coupled.add(int(m.wrap_objid[w]))
    for e in range(m.neq):
        if m.eq_type[e] == mujoco.mjtEq.mjEQ_JOINT:
            coupled |= {int(m.eq_obj1id[e]), int(m.eq_obj2id[e])}
    driven = {
        int(m.actuator_trnid[a, 0])
        for a in range(m.nu)
        if m.actuator_trntype[a] == mujoco.mjtTrn.mjTRN_JOINT
    }
    kinds = (int(_JNT.mjJNT_HINGE), int(_JNT.mjJNT_SLIDE))
    return {j for j in driven - coupled if int(m.jnt_type[j]) in kinds}


def _subtree(m: mujoco.MjModel, b: int) -> set[int]:
    out, todo = set(), [b]
    while todo:
        x = todo.pop()
        out.add(x)
        todo += [int(c) for c in np.flatnonzero(m.body_parentid == x) if c != x]
    return out


def _extra_roots(m: mujoco.MjModel, chain: set[int]) -> list[int]:
    """The bodies to remove: each body that carries a joint off the chain (a finger, a free
    prop), climbing only through parents that carry such joints too — so a jointless hand
    that holds the fingers stays, welded to the chain with its mass."""
    chain_bodies = {int(m.jnt_bodyid[j]) for j in chain}
    off = {int(m.jnt_bodyid[j]) for j in range(m.njnt) if j not in chain}
    roots = set()
    for b in off:
        while int(m.body_parentid[b]) in off:
            b = int(m.body_parentid[b])
        if _subtree(m, b) & chain_bodies:
            j = next(j for j in range(m.njnt) if j not in chain and m.jnt_bodyid[j] == b)
            raise ModelError(
                f"joint '{mujoco.mj_id2name(m, _OBJ.mjOBJ_JOINT, j) or j}' sits between joints "
                "of the chain: name the chain's joints with --joints, including it"
            )
        roots.add(b)
    return sorted(roots)


def adapt(
    path: str | Path,
    joints: list[str] | None = None,
    keep_mass: bool = False,
    torque_limit: float | None = None,
) -> Adapted:
    """The scoreable model of the MJCF at ``path`` (module docstring)."""
    path = Path(path)
    try:
        spec = mujoco.MjSpec.from_file(str(path))
        m = spec.compile()
    except ValueError as exc:
        raise ModelError(f"{path}: MuJoCo cannot compile it: {one_line(exc)}") from None
    changes, warnings = [], []
    chain = _chain(m, joints)
    if not chain:
        raise ModelError(f"{path}: no actuated hinge or slide joint found; name them with --joints")
    names = {j: mujoco.mj_id2name(m, _OBJ.mjOBJ_JOINT, j) for j in chain}
    for kind, items in (
        ("tendon", spec.tendons),
        ("equality constraint", spec.equalities),
        ("sensor", spec.sensors),
        ("keyframe", spec.keys),
    ):
        for item in list(items):
            changes.append(f"removed {kind} '{item.name or '(unnamed)'}'")
            spec.delete(item)
    kept = set(names.values())
    roots = _extra_roots(m, chain)
    for a, act in list(enumerate(spec.actuators)):
        target = act.target if act.trntype == mujoco.mjtTrn.mjTRN_JOINT else None
        label = act.name or f"{a} on {act.target}"
        if target not in kept:
            changes.append(f"removed actuator '{label}' (it drives no joint of the chain)")
            spec.delete(act)
            continue
        j = mujoco.mj_name2id(m, _OBJ.mjOBJ_JOINT, target)
        motor = act.dyntype == 0 and act.gaintype == 0 and act.biastype == 0 and act.gainprm[0] == 1
        if m.jnt_actfrclimited[j]:  # the compiled model: defaults and autolimits resolved
            lo, hi, source = *m.jnt_actfrcrange[j], "the joint's actuatorfrcrange"
        elif m.actuator_forcelimited[a]:
            lo, hi, source = *m.actuator_forcerange[a], "the actuator's forcerange"
        elif torque_limit is not None:
            lo, hi, source = -torque_limit, torque_limit, "--torque-limit"
        else:
            lo = hi = source = None
        if not motor:
            act.set_to_motor()
            changes.append(f"actuator '{label}' on joint '{target}': a servo → <motor>")
        if source is not None:
            gear = act.gear[0] or 1.0
            act.ctrllimited = mujoco.mjtLimited.mjLIMITED_TRUE
            act.ctrlrange = [lo / gear, hi / gear]
            act.forcelimited = mujoco.mjtLimited.mjLIMITED_FALSE
            changes.append(
                f"actuator '{label}': ctrlrange [{lo / gear:g}, {hi / gear:g}] from {source}"
            )
        elif not motor:
            act.ctrllimited = mujoco.mjtLimited.mjLIMITED_FALSE
            warnings.append(
                f"joint '{target}' has no torque limit in the file: its motor is unlimited; "
                "give one with --torque-limit T [N m]"
            )
    for b in roots:
        body = spec.body(mujoco.mj_id2name(m, _OBJ.mjOBJ_BODY, b))
        what = mujoco.mj_id2name(m, _OBJ.mjOBJ_BODY, b)
        if keep_mass and m.body_parentid[b] != 0:
            for j in list(body.find_all(_OBJ.mjOBJ_JOINT)):
                spec.delete(j)
            changes.append(f"welded body '{what}' and its subtree (joints removed, mass kept)")
        else:
            spec.delete(body)
            changes.append(f"removed body '{what}' and its subtree (joints off the chain)")
    friction = []
    for j in spec.joints:
        friction.append(float(j.frictionloss))
        if j.frictionloss > 0:
            changes.append(
                f"joint '{j.name}': frictionloss {j.frictionloss:g} → the smooth Coulomb term"
            )
            j.frictionloss = 0.0
    if any(friction):
        spec.add_numeric(name="coulomb_friction", data=friction)
        spec.add_numeric(name="coulomb_velocity", data=[V_S])
        changes.append(f"added the Coulomb numerics (F_c per joint, v_s = {V_S:g} rad/s)")
    for body in spec.bodies:
        if body.gravcomp:
            changes.append(f"body '{body.name}': gravcomp {body.gravcomp:g} → 0")
            body.gravcomp = 0.0
    spec.option.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_CONTACT)
    changes.append("contacts disabled (<flag contact='disable'/>)")
    meshdir = Path(spec.meshdir or ".")
    if not meshdir.is_absolute():
        spec.meshdir = str((path.parent / meshdir).resolve())
        if spec.meshes:
            changes.append(f"meshdir made absolute: {spec.meshdir}")
    try:
        spec.compile()
        xml = spec.to_xml()
    except ValueError as exc:
        raise ModelError(f"{path}: the adapted model does not compile: {one_line(exc)}") from None
    return Adapted(xml=xml, changes=tuple(changes), warnings=tuple(warnings))

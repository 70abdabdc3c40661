"""``lbcl-mj adapt``: a scoreable arm from a published one — every change made, one line each.

A published arm (MuJoCo Menagerie and the like) is built to be simulated, not to be the
unknown f of ẍ = f + u: position servos, a gripper with tendons and equality constraints,
props and targets, contacts, dry friction. :func:`adapt` edits the model with MjSpec:

- the **chain**: the joints given (``joints``), else every hinge or slide joint driven by an
  actuator of its own and not coupled by a tendon or an equality constraint — less a hand's
  fingers: branches below the chain's first joint each shorter than the path above them
  (two arms, or branches as long as the path, stay for the intake to refuse);
- every **body that carries a joint off the chain** (a gripper's finger, a free prop), with its
  subtree, is removed with what refers to it, or, with ``keep_mass``, welded (its joints
  deleted, its mass kept); a jointless body between (a hand) stays, welded, with its mass;
- a **free or ball joint in the chain's way** — a floating base, a ball joint between chain
  joints — is welded (deleted: its body fixed to its parent at the reference pose; a chain
  lbcl-mj scores is of hinges and slides), with a warning for a ball joint (the arm scored is
  the file's with it locked); a hinge or slide off the chain in its way is refused with the
  advice that works (name it with ``joints``, and ``torque_limit`` for its motor);
- **tendons, equality constraints, sensors, keyframes** and actuators not on a chain joint are
  removed (they refer to what was removed, or are not part of the plant), and so are lights
  and cameras that target a removed body; a chain joint named with ``joints`` that no actuator
  drives gets a ``<motor>`` limited to ``torque_limit`` (refused without one);
- every actuator on a chain joint becomes a ``<motor>`` (gear kept), its ctrlrange the joint's
  ``actuatorfrcrange`` or the actuator's ``forcerange`` — or ``torque_limit`` where the file
  states none (a warning otherwise: the motor is then unlimited);
- **contacts** are disabled; ``frictionloss`` becomes the smooth Coulomb numerics with the same
  values (v_s = 0.05 rad/s); ``gravcomp`` is set to 0;
- meshes and textures are kept by reference: ``meshdir`` and ``texturedir`` are written
  relative to the folder the output goes to (so it compiles there, holds no machine path and
  moves with that folder); the file's timestep and integrator are kept;
- the result is checked by the arm intake (``plant/intake.py``) as every run will check it:
  what it would refuse is returned in :attr:`Adapted.refused` (the CLI exits 2 with it).

The output is written with ``MjSpec.to_xml`` (which writes numbers to 6 significant digits:
the truth reads the written file itself, so truth and plant still agree).
"""

from __future__ import annotations

import os
import re
import shutil
from dataclasses import dataclass
from pathlib import Path

import mujoco
import numpy as np

from lbcl_mj.errors import ModelError, one_line
from lbcl_mj.io import atomic_path
from lbcl_mj.plant.intake import inspect_arm

V_S = 0.05  # the Coulomb numerics' tanh width for converted frictionloss [rad/s]
FORCERANGE = "the actuator's forcerange"
_JNT = mujoco.mjtJoint
_OBJ = mujoco.mjtObj


@dataclass(frozen=True)
class Adapted:
    xml: str  # the scoreable model
    changes: tuple[str, ...]  # every change, one line each
    warnings: tuple[str, ...]
    refused: str = ""  # what the arm intake would refuse in it ("" when every run takes it)


def _named(m: mujoco.MjModel, names: list[str]) -> set[int]:
    """The ids of the joints named with ``--joints``."""
    ids = {mujoco.mj_name2id(m, _OBJ.mjOBJ_JOINT, n): n for n in names}
    missing = [n for i, n in ids.items() if i < 0]
    if missing:
        raise ModelError(f"--joints: no joint named {missing[0]!r} in the model")
    return set(ids)


def _driven(m: mujoco.MjModel, every: bool = False) -> set[int]:
    """Every hinge or slide joint driven by an actuator of its own (``every``: driven or not),
    not coupled by a tendon or an equality constraint."""
    coupled = set()
    for t in range(m.ntendon):
        for w in range(m.tendon_adr[t], m.tendon_adr[t] + m.tendon_num[t]):
            if m.wrap_type[w] == mujoco.mjtWrap.mjWRAP_JOINT:
                coupled.add(int(m.wrap_objid[w]))
    for e in range(m.neq):
        if m.eq_type[e] == mujoco.mjtEq.mjEQ_JOINT:
            coupled |= {int(m.eq_obj1id[e]), int(m.eq_obj2id[e])}
    driven = (
        set(range(m.njnt))
        if every
        else {
            int(m.actuator_trnid[a, 0])
            for a in range(m.nu)
            if m.actuator_trntype[a] == mujoco.mjtTrn.mjTRN_JOINT
        }
    )
    kinds = (int(_JNT.mjJNT_HINGE), int(_JNT.mjJNT_SLIDE))
    return {j for j in driven - coupled if int(m.jnt_type[j]) in kinds}


def _trunk(m: mujoco.MjModel, chain: set[int]) -> set[int]:
    """``chain`` without a hand's fingers: where the joints branch below the chain's first
    joint into branches each shorter than the path above them (the fingers of a gripper
    driven by actuators of their own), the path alone; two chains from one body above every
    joint (two arms), or branches as long as the path, are left for the intake to refuse."""
    bodies = {int(m.jnt_bodyid[j]) for j in chain}

    def parent_in(b: int) -> int | None:  # the nearest chain body above b
        while b:
            b = int(m.body_parentid[b])
            if b in bodies:
                return b
        return None

    up = {b: parent_in(b) for b in bodies}
    roots = [b for b, p in up.items() if p is None]
    if len(roots) != 1:
        return chain
    path, b = [roots[0]], roots[0]
    while True:
        below = [c for c, p in up.items() if p == b]
        if len(below) != 1:
            break
        b = below[0]
        path.append(b)
    keep = {j for j in chain if int(m.jnt_bodyid[j]) in path}
    if len(below) < 2:  # the path ends at a leaf: one chain
        return chain
    longest = max(sum(1 for j in chain if int(m.jnt_bodyid[j]) in _subtree(m, c)) for c in below)
    return keep if longest < len(keep) else chain


def _choose(m: mujoco.MjModel, chain: set[int]) -> str:
    """For joints in two or more chains from the world, the ``--joints`` of each (its hand's
    fingers left off as :func:`_trunk` leaves them); "" for one chain."""
    by_root: dict[int, set[int]] = {}
    for j in chain:  # MuJoCo's body_rootid: the world's child a body hangs from
        by_root.setdefault(int(m.body_rootid[m.jnt_bodyid[j]]), set()).add(j)
    if len(by_root) < 2:
        return ""
    name = lambda obj, i: mujoco.mj_id2name(m, obj, i)  # noqa: E731
    each = [
        f"'{name(_OBJ.mjOBJ_BODY, root)}': --joints "
        + ",".join(name(_OBJ.mjOBJ_JOINT, j) for j in sorted(_trunk(m, joints)))
        for root, joints in sorted(by_root.items())
    ]
    return "; choose one chain with --joints — " + "; ".join(each)


_REFERRING = (  # what adapt removes anyway, and what may refer to a scene's elements
    ("tendon", "tendons"),
    ("equality constraint", "equalities"),
    ("sensor", "sensors"),
    ("keyframe", "keys"),
)


def _remove_referring(spec) -> list[str]:
    """Delete the tendons, equality constraints, sensors and keyframes; a line for each."""
    removed = []
    for kind, attr in _REFERRING:
        for item in list(getattr(spec, attr)):
            removed.append(f"removed {kind} '{item.name or '(unnamed)'}'")
            spec.delete(item)
    return removed


def _compile_without_references(spec, changes: list[str], warnings: list[str], why: str):
    """The model of a fragment that refers to its scene (an equality on the scene's mocap
    body, say), compiled without the elements adapt removes anyway; None if it still does not
    compile (``spec`` may be left without them). Each removal is said in ``changes``."""
    if spec is None:
        return None
    removed = _remove_referring(spec)
    try:
        m = spec.compile()
    except ValueError:
        return None
    changes += removed
    warnings.append(
        f"MuJoCo cannot compile the file as it is ({why}): it compiles without its tendons, "
        "equality constraints, sensors and keyframes, which adapt removes anyway — what they "
        "coupled is not known to the chain's choice"
    )
    return m


def _subtree(m: mujoco.MjModel, b: int) -> set[int]:
    out, todo = set(), [b]
    while todo:
        x = todo.pop()
        out.add(x)
        todo += [int(c) for c in np.flatnonzero(m.body_parentid == x) if c != x]
    return out


_WELDED = (int(_JNT.mjJNT_FREE), int(_JNT.mjJNT_BALL))  # joints no chain of lbcl-mj can hold


def welds(m: mujoco.MjModel, chain: set[int]) -> list[int]:
    """The free and ball joints on the chain's way — a free-floating base, a ball joint
    between joints of the chain: the chains lbcl-mj scores are hinges and slides (the truth,
    the controller), so these are welded (deleted: the body fixed to its parent at the
    model's reference pose), which is what a fixed-base arm study needs."""
    chain_bodies = {int(m.jnt_bodyid[j]) for j in chain}
    return [
        j
        for j in range(m.njnt)
        if j not in chain
        and int(m.jnt_type[j]) in _WELDED
        and _subtree(m, int(m.jnt_bodyid[j])) & chain_bodies
    ]


def _extra_roots(m: mujoco.MjModel, chain: set[int], welded: set[int] = frozenset()) -> list[int]:
    """The bodies to remove: each body that carries a joint off the chain (a finger, a free
    prop), climbing only through parents that carry such joints too — so a jointless hand
    that holds the fingers stays, welded to the chain with its mass; ``welded``: joints that
    stay off the chain by being welded (:func:`welds`), whose bodies stay."""
    chain_bodies = {int(m.jnt_bodyid[j]) for j in chain}
    off = {int(m.jnt_bodyid[j]) for j in range(m.njnt) if j not in chain and j not in welded}
    roots = set()
    for b in off:
        while int(m.body_parentid[b]) in off:
            b = int(m.body_parentid[b])
        if _subtree(m, b) & chain_bodies:
            j = next(j for j in range(m.njnt) if j not in chain and m.jnt_bodyid[j] == b)
            raise ModelError(
                f"joint '{mujoco.mj_id2name(m, _OBJ.mjOBJ_JOINT, j) or j}' sits between joints "
                "of the chain: name the chain's joints with --joints, including it (and give "
                "--torque-limit T for a motor on it if it has none)"
            )
        roots.add(b)
    # a root inside another's subtree (a finger under a removed arm) goes with that one: it
    # must not be removed twice
    nested = {r for r in roots for other in roots if other != r and r in _subtree(m, other)}
    return sorted(roots - nested)


def _asset_dirs(spec: mujoco.MjSpec, source: Path, out_dir: Path | None) -> dict[str, str]:
    """``meshdir`` and ``texturedir`` (where the model has files there) pointing at the
    original's assets from ``out_dir``, the folder the output goes to — relative, so the output
    holds no machine path and moves with its folder — or absolute when no folder is given; a
    folder the file states as absolute is kept. Returns {attribute: value} to set."""

    def files(items) -> bool:
        return any(getattr(x, "file", "") or any(getattr(x, "cubefiles", ())) for x in items)

    used = {  # MJCF: meshes, height fields and skins from meshdir; textures from texturedir
        "meshdir": files(spec.meshes) or files(spec.hfields) or files(spec.skins),
        "texturedir": files(spec.textures),
    }
    out = {}
    for attr, needed in used.items():
        given = getattr(spec, attr) or ""
        if needed and not Path(given).is_absolute():
            where = (source.parent / given).resolve()
            rel = None if out_dir is None else os.path.relpath(where, Path(out_dir).resolve())
            out[attr] = str(where) if rel is None else rel
    return out


def adapt(
    path: str | Path,
    joints: list[str] | None = None,
    keep_mass: bool = False,
    torque_limit: float | None = None,
    out_dir: str | Path | None = None,
    copy_assets: bool = False,
) -> Adapted:
    """The scoreable model of the MJCF at ``path`` (module docstring); ``out_dir``: the folder
    it will be written to, which its asset folders are made relative to (absolute without it);
    ``copy_assets``: the files copied into ``out_dir/assets`` instead, so the output needs
    nothing of the original's folder."""
    path = Path(path)
    changes, warnings, spec = [], [], None
    try:
        spec = mujoco.MjSpec.from_file(str(path))
        m = spec.compile()
    except ValueError as exc:
        m = _compile_without_references(spec, changes, warnings, one_line(exc))
        if m is None:
            raise ModelError(f"{path}: MuJoCo cannot compile it: {one_line(exc)}") from None
    candidates = set() if joints else _driven(m)
    if not joints and not candidates and torque_limit is not None:  # no actuators at all
        candidates = _driven(m, every=True)  # every free hinge and slide, a motor each
        changes.append(
            "no actuator drives a joint: the chain is every hinge and slide joint (--torque-limit)"
        )
    chain = _named(m, joints) if joints else _trunk(m, candidates)
    fingers = sorted(candidates - chain)
    if fingers:
        changes.append(
            "joints "
            + ", ".join(f"'{mujoco.mj_id2name(m, _OBJ.mjOBJ_JOINT, j)}'" for j in fingers)
            + " branch off below the chain's last joint (a hand's fingers): left off the chain"
        )
    if not chain:
        raise ModelError(
            f"{path}: no actuated hinge or slide joint found; give --torque-limit T [N m] to "
            "put a motor on every hinge and slide joint (or name the chain with --joints)"
        )
    warnings += _degrees(m, path)
    names = {j: mujoco.mj_id2name(m, _OBJ.mjOBJ_JOINT, j) for j in chain}
    changes += _remove_referring(spec)
    kept = set(names.values())
    welded = welds(m, chain)
    for j in welded:
        name = mujoco.mj_id2name(m, _OBJ.mjOBJ_JOINT, j) or ""
        body = mujoco.mj_id2name(m, _OBJ.mjOBJ_BODY, int(m.jnt_bodyid[j]))
        kind = "free joint (a floating base)" if m.jnt_type[j] == _JNT.mjJNT_FREE else "ball joint"
        # the body's own joint of that type (a free or ball joint may be unnamed)
        spec.delete(next(x for x in spec.body(body).joints if int(x.type) == m.jnt_type[j]))
        name = name or f"(unnamed, of body {body})"
        changes.append(
            f"welded {kind} '{name}': its body fixed to its parent at the reference pose (a "
            "chain lbcl-mj scores is of hinges and slides)"
        )
        if m.jnt_type[j] == _JNT.mjJNT_BALL:
            warnings.append(
                f"ball joint '{name}' in the chain's way is welded: the arm scored is the file's "
                "with it locked; to score its motion, model it as hinges"
            )
    roots = _extra_roots(m, chain, set(welded))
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
            lo, hi, source = *m.actuator_forcerange[a], FORCERANGE
        elif torque_limit is not None:
            lo, hi, source = -torque_limit, torque_limit, "--torque-limit"
        else:
            lo = hi = source = None
        if not motor:
            act.set_to_motor()
            changes.append(f"actuator '{label}' on joint '{target}': a servo → <motor>")
        if source is not None:
            gear = act.gear[0] or 1.0
            if source == FORCERANGE:  # the actuator's force, before the gear: a motor's ctrl
                c_lo, c_hi = lo, hi
            else:  # a joint torque τ = gear · ctrl (a negative gear swaps the ends)
                c_lo, c_hi = sorted((lo / gear, hi / gear))
            t_lo, t_hi = sorted((gear * c_lo, gear * c_hi))
            act.ctrllimited = mujoco.mjtLimited.mjLIMITED_TRUE
            act.ctrlrange = [c_lo, c_hi]
            act.forcelimited = mujoco.mjtLimited.mjLIMITED_FALSE
            changes.append(
                f"actuator '{label}': ctrlrange [{c_lo:g}, {c_hi:g}] from {source} "
                f"(joint torque [{t_lo:g}, {t_hi:g}] N m at gear {gear:g})"
            )
        elif not motor:
            act.ctrllimited = mujoco.mjtLimited.mjLIMITED_FALSE
            warnings.append(
                f"joint '{target}' has no torque limit in the file: its motor is unlimited; "
                "give one with --torque-limit T [N m]"
            )
    driven = {act.target for act in spec.actuators if act.trntype == mujoco.mjtTrn.mjTRN_JOINT}
    for name in sorted(kept - driven):  # a chain joint named with --joints that has no motor
        if torque_limit is None:
            raise ModelError(
                f"{path}: joint '{name}' has no actuator: give --torque-limit T [N m] to add a "
                "motor on each chain joint that has none"
            )
        act = spec.add_actuator(name=f"{name}_motor", target=name)
        act.trntype = mujoco.mjtTrn.mjTRN_JOINT
        act.set_to_motor()
        act.ctrllimited = mujoco.mjtLimited.mjLIMITED_TRUE
        act.ctrlrange = [-torque_limit, torque_limit]
        changes.append(
            f"added motor '{name}_motor' on joint '{name}': ctrlrange "
            f"[{-torque_limit:g}, {torque_limit:g}] from --torque-limit"
        )
    for b in roots:
        body = spec.body(mujoco.mj_id2name(m, _OBJ.mjOBJ_BODY, b))
        what = mujoco.mj_id2name(m, _OBJ.mjOBJ_BODY, b)
        if keep_mass and m.body_parentid[b] != 0:
            for j in list(body.find_all(_OBJ.mjOBJ_JOINT)):
                spec.delete(j)
            changes.append(f"welded body '{what}' and its subtree (joints removed, mass kept)")
        else:
            _remove(spec, m, b, changes, "and its subtree (joints off the chain)")
    trees = {int(m.body_rootid[m.jnt_bodyid[j]]) for j in chain}
    for b in range(1, m.nbody):  # scenery: Pinocchio reads the world's first body tree only
        if m.body_parentid[b] == 0 and b not in roots and b not in trees:
            why = "(fixed to the world, no joint of the chain: no part of the arm's dynamics)"
            _remove(spec, m, b, changes, why, label="static body")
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
    given = {attr: getattr(spec, attr) or "" for attr in ("meshdir", "texturedir")}
    written = _asset_dirs(spec, path, out_dir)
    for attr, value in _asset_dirs(spec, path, None).items():
        setattr(spec, attr, value)  # absolute while it compiles here
    try:
        compiled = spec.compile()
    except ValueError as exc:
        raise ModelError(
            f"{path}: the adapted model does not compile: {one_line(exc)}{_hint(exc)}"
        ) from None
    if out_dir is not None:  # the relative folders below are read from where it will be
        spec.modelfiledir = str(Path(out_dir).resolve()) + os.sep
    if copy_assets:
        if out_dir is None:
            raise ModelError("--copy-assets needs the output's folder (-o)")
        copied, used = _copy_assets(spec, Path(out_dir))
        written = dict.fromkeys(used, ASSETS)
        changes.append(f"copied {copied} asset files into {ASSETS}/ beside the output")
    for attr, value in written.items():
        setattr(spec, attr, value)
        if Path(value) != Path(given[attr] or "."):
            changes.append(f"{attr} '{given[attr]}' → '{value}' (from the output's folder)")
    xml = spec.to_xml()
    try:
        inspect_arm(compiled, path)
        refused = ""
    except ModelError as exc:  # the intake's numbered problems: what every run would say
        refused = str(exc).removeprefix(f"{path}: ") + _choose(m, chain)
    return Adapted(xml=xml, changes=tuple(changes), warnings=tuple(warnings), refused=refused)


ASSETS = "assets"  # the folder beside the output that --copy-assets fills


def _remove(spec, m: mujoco.MjModel, b: int, changes: list[str], why: str, label="body") -> None:
    """Delete body ``b`` (a name of ``m``) from ``spec`` with the lights and cameras that
    target it or its subtree (they would not compile), each said in ``changes``."""
    what = mujoco.mj_id2name(m, _OBJ.mjOBJ_BODY, b)
    gone = {mujoco.mj_id2name(m, _OBJ.mjOBJ_BODY, x) for x in _subtree(m, b)}
    for kind, items in (("light", spec.lights), ("camera", spec.cameras)):
        for item in list(items):
            if item.targetbody and item.targetbody in gone:
                changes.append(
                    f"removed {kind} '{item.name or '(unnamed)'}' (it targets the "
                    f"removed body '{item.targetbody}')"
                )
                spec.delete(item)
    spec.delete(spec.body(what))
    changes.append(f"removed {label} '{what}' {why}")


def _copy_assets(spec: mujoco.MjSpec, out_dir: Path) -> tuple[int, set[str]]:
    """Copy every mesh, height-field, skin and texture file the model reads (from its
    folders, absolute while it compiled) into ``out_dir/assets``, keeping their relative
    names (an absolute one by its file name, which the model then uses); (how many were
    copied, the folder attributes the copies answer). A file already there with the same
    bytes is left as it is."""
    target, count, used = out_dir / ASSETS, 0, set()
    items = [("meshdir", x) for x in (*spec.meshes, *spec.hfields, *spec.skins)]
    items += [("texturedir", x) for x in spec.textures]
    for attr, item in items:
        names = [item.file, *getattr(item, "cubefiles", ())]
        for i, name in enumerate(n for n in names if n):
            used.add(attr)
            absolute = Path(name).is_absolute()
            src = Path(name) if absolute else Path(getattr(spec, attr) or ".") / name
            dest = target / (Path(name).name if absolute else name)
            if not (dest.exists() and dest.read_bytes() == src.read_bytes()):
                dest.parent.mkdir(parents=True, exist_ok=True)
                with atomic_path(dest) as tmp:
                    shutil.copyfile(src, tmp)
                count += 1
            if absolute and i == 0 and item.file == name:
                item.file = Path(name).name  # the copy, from the assets folder
    return count, used


DEGREES_BELOW = np.pi / 18  # [rad] every hinge range inside ±10°: read in degrees, likely


def _degrees(m: mujoco.MjModel, path: Path) -> list[str]:
    """A warning when MuJoCo read the file's angles in degrees (MJCF's default: no
    ``<compiler angle>``) and every limited hinge's range is then inside ±10° — ranges written
    in radians (±2.4) and read as degrees."""
    text = path.read_text(encoding="utf-8", errors="replace")
    if re.search(r"<compiler\b[^>]*\bangle\s*=", text):
        return []
    hinges = [j for j in range(m.njnt) if m.jnt_type[j] == _JNT.mjJNT_HINGE and m.jnt_limited[j]]
    if not hinges or np.abs(m.jnt_range[hinges]).max() >= DEGREES_BELOW:
        return []
    return [
        f"{path.name} states no <compiler angle>, so MuJoCo read its angles in degrees (MJCF's "
        f"default), and every hinge range is then inside ±10°: if they are radians, add "
        '<compiler angle="radian"/> to the file'
    ]


def _hint(exc: Exception) -> str:
    """A hint for a compile error a removal can cause: an element that targets a removed
    body (a light, a camera)."""
    text = str(exc)
    if "unknown target body" in text or "unknown body" in text:
        return (
            " — it targets a body adapt removed: keep the bodies with --keep-mass, or delete "
            "that element from the model first"
        )
    return ""

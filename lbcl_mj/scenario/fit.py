"""A scenario against its plant's model: joint counts, joint ranges, the physics step.

Loading a scenario compiles its MJCF and runs the model intake (``plant/intake.py``; compiled
once per process for the same file, ``plant/mujoco_plant.compile_model``), so a model lbcl-mj
cannot score is refused before anything runs, and asks the plant kind whether the model can
be one (``plant/kinds/``: the paper kind needs a double integrator). Then:

- every per-joint list (reference, initial state) has one entry per joint; Ω (the
  off-trajectory box) one bound or one per coordinate of X = [q; q̇]; ``network.f_scale`` one
  per joint when used;
- the physics step and integrator are the model file's unless the scenario sets them, and
  the choice is written into ``Scenario.notes`` (printed by the commands, kept in results);
  the control period must be a whole number of physics steps;
- the initial q, the reference x_d(t) over [0, T] and the positions of Ω stay inside every
  limited joint's range, less its ``margin`` (where MuJoCo's limit starts to act): outside it
  the truth f(q, q̇) does not describe the plant.
"""

from __future__ import annotations

import dataclasses

import mujoco
import numpy as np

from lbcl_mj.control.reference import sum_of_sines
from lbcl_mj.errors import ModelError, ScenarioError
from lbcl_mj.plant.intake import ArmInfo
from lbcl_mj.plant.kinds import get_kind
from lbcl_mj.plant.mujoco_plant import compile_model
from lbcl_mj.scenario.budget import check_budget
from lbcl_mj.scenario.schema import Scenario

Array = np.ndarray
MAX_SAMPLES = 200_000  # reference samples checked against the joint ranges


def fit_to_model(sc: Scenario, path: str) -> Scenario:
    """Check ``sc`` against its model; fill in what the model decides (see the module)."""
    try:
        compiled = compile_model(sc.model_path())
    except ModelError as exc:
        raise ScenarioError(path, "plant.model", str(exc)) from None
    info = compiled.info
    why = get_kind(sc.plant.kind).check(compiled, dataclasses.asdict(sc.plant))
    if why is not None:
        raise ScenarioError(path, "plant.model", why)
    _check_lengths(sc, info, path)
    check_budget(sc, info.n, path)
    n = info.n
    sc = dataclasses.replace(
        sc,
        initial=dataclasses.replace(sc.initial, qd=sc.initial.qd or [0.0] * n),
        reference=dataclasses.replace(sc.reference, offset=sc.reference.offset or [0.0] * n),
    )
    sc = _physics(sc, info, path)
    _check_ranges(sc, info, path)
    return _payload(sc, compiled, path)


def _payload(sc: Scenario, compiled, path: str) -> Scenario:
    """A payload's body and position resolved against the model (the body of the last joint,
    its first site or centre of mass), written into the scenario and noted."""
    ev = sc.events
    if not ev.payload_mass > 0:
        return sc
    if not get_kind(sc.plant.kind).rigid_body:
        raise ScenarioError(
            path,
            "events.payload_mass",
            f"a payload needs a rigid-body plant (plant.kind = 'arm'), not {sc.plant.kind!r}: "
            "its truth would not follow the change",
        )
    m = compiled.model
    body = ev.payload_body or mujoco.mj_id2name(
        m, mujoco.mjtObj.mjOBJ_BODY, int(m.jnt_bodyid[m.njnt - 1])
    )
    b = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, body)
    if b <= 0:
        names = [mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_BODY, i) for i in range(1, m.nbody)]
        raise ScenarioError(
            path,
            "events.payload_body",
            f"{body!r} is not a body of {sc.model_path().name}; expected one of {names}",
        )
    pos, where = ev.payload_pos, "as set"
    if pos is None:
        sites = np.flatnonzero(m.site_bodyid == b)
        if len(sites):
            name = mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_SITE, int(sites[0]))
            pos, where = m.site_pos[sites[0]].tolist(), f"at its site {name!r}"
        else:
            pos, where = m.body_ipos[b].tolist(), "at its centre of mass"
    note = (
        f"payload: {ev.payload_mass:g} kg on body {body!r} at {np.round(pos, 4).tolist()} m "
        f"({where}) from t = {ev.payload_time:g} s"
    )
    events = dataclasses.replace(ev, payload_body=body, payload_pos=[float(p) for p in pos])
    return dataclasses.replace(sc, events=events, notes=(*sc.notes, note))


def _joints(sc: Scenario, info: ArmInfo) -> str:
    names = ", ".join(f"'{j}'" for j in info.joints)
    return f"one per joint of {sc.model_path().name} ({names})"


def _check_lengths(sc: Scenario, info: ArmInfo, path: str) -> None:
    n = info.n
    for prefix, section in (
        ("reference", sc.reference),
        ("initial", sc.initial),
        ("events", sc.events),
    ):
        for f in dataclasses.fields(section):
            value = getattr(section, f.name)
            if f.metadata.get("per_joint") and value is not None and len(value) != n:
                raise ScenarioError(
                    path,
                    f"{prefix}.{f.name}",
                    f"expected {n} values, {_joints(sc, info)}, got {len(value)}",
                )
    lo, hi = box(sc, 2 * n, path)
    if not np.all(lo < hi):
        raise ScenarioError(
            path, "metrics.offtraj_high", "must be > metrics.offtraj_low in every coordinate"
        )
    net = sc.network
    if net.output_scaling == "value" and (len(net.f_scale) != n or min(net.f_scale) <= 0):
        raise ScenarioError(
            path, "network.f_scale", f"expected {n} values > 0 [rad/s²], {_joints(sc, info)}"
        )
    if net.output_scaling != "value" and net.f_scale:
        raise ScenarioError(path, "network.f_scale", "is used only with output_scaling = 'value'")


def box(sc: Scenario, size: int, path: str = "<scenario>") -> tuple[Array, Array]:
    """Ω = [offtraj_low, offtraj_high] per coordinate of X (each a number or ``size`` numbers)."""
    out = []
    for key in ("offtraj_low", "offtraj_high"):
        value = getattr(sc.metrics, key)
        arr = (
            np.broadcast_to(np.asarray(value, dtype=float), (size,))
            if np.ndim(value) == 0
            else np.asarray(value, dtype=float)
        )
        if arr.shape != (size,):
            what = f"expected one number or {size} (one per coordinate of X = [q; q̇])"
            raise ScenarioError(path, f"metrics.{key}", f"{what}, got {len(value)}")
        out.append(arr.copy())
    return out[0], out[1]


def _physics(sc: Scenario, info: ArmInfo, path: str) -> Scenario:
    """The physics step and integrator: the scenario's, else the model file's; noted."""
    dt = sc.sim.physics_dt or info.timestep
    integrator = sc.sim.integrator or info.integrator
    ratio = sc.sim.control_dt / dt
    if ratio < 1 - 1e-9 or abs(ratio - round(ratio)) > 1e-6:
        key = "sim.physics_dt" if sc.sim.physics_dt else "sim.control_dt"
        origin = "the scenario" if sc.sim.physics_dt else "the model"
        raise ScenarioError(
            path,
            key,
            f"the physics step {dt:g} s (from {origin}) must divide "
            f"sim.control_dt = {sc.sim.control_dt} s exactly; set sim.physics_dt "
            "or sim.control_dt",
        )
    own = (sc.sim.physics_dt is not None, sc.sim.integrator is not None)
    model = f"the model file {sc.model_path().name}"
    where = {
        (True, True): "both set by the scenario",
        (False, False): f"both from {model}",
        (True, False): f"timestep set by the scenario, integrator from {model}",
        (False, True): f"integrator set by the scenario, timestep from {model}",
    }[own]
    note = (
        f"physics: {integrator} at {1e3 * dt:g} ms, {round(ratio)} steps per control step ({where})"
    )
    sim = dataclasses.replace(sc.sim, physics_dt=dt, integrator=integrator)
    return dataclasses.replace(sc, sim=sim, notes=(*sc.notes, note))


def _inner(info: ArmInfo) -> tuple[Array, Array]:
    """Joint ranges less the limit margins (±inf where unlimited)."""
    return info.ranges[:, 0] + info.margins, info.ranges[:, 1] - info.margins


def _check_ranges(sc: Scenario, info: ArmInfo, path: str) -> None:
    lo, hi = _inner(info)
    q0, (o_lo, o_hi) = np.asarray(sc.initial.q), box(sc, 2 * info.n)
    checks = (
        ("initial.q", q0),
        ("metrics.offtraj_low", o_lo[: info.n]),
        ("metrics.offtraj_high", o_hi[: info.n]),
    )
    for key, values in checks:
        bad = np.flatnonzero((values < lo) | (values > hi))
        if len(bad):
            j = int(bad[0])
            raise ScenarioError(
                path,
                key,
                f"{values[j]:g} leaves joint '{info.joints[j]}''s "
                f"range [{lo[j]:g}, {hi[j]:g}] (jnt_range less margin), where "
                "the truth describes the plant",
            )
    t, x = _reference_extremes(sc, lo, hi)
    if t is not None:
        j, value = x
        raise ScenarioError(
            path,
            "reference.amplitude",
            f"the reference leaves joint "
            f"'{info.joints[j]}''s range [{lo[j]:g}, {hi[j]:g}]: it reaches "
            f"{value:.4g} at t = {t:.4g} s",
        )


def _reference_extremes(sc: Scenario, lo: Array, hi: Array):
    """(None, None) if x_d(t) stays inside [lo, hi] on [0, T]; else (t, (joint, x_d,j(t)))."""
    ref = sc.reference
    r = sum_of_sines(ref.amplitude, ref.omega, ref.phase, ref.offset)
    reach = np.abs(r.amplitude).sum(axis=1)
    if np.all(r.offset - reach >= lo) and np.all(r.offset + reach <= hi):
        return None, None  # the bound Σ|A| already proves it
    K = round(sc.sim.duration / sc.sim.control_dt) + 1
    t = np.linspace(0.0, sc.sim.duration, min(K, MAX_SAMPLES))
    x = r.offset + np.einsum(
        "jm,tjm->tj", r.amplitude, np.sin(r.omega[None] * t[:, None, None] + r.phase[None])
    )
    out = (x < lo) | (x > hi)
    if not out.any():
        return None, None
    k, j = np.argwhere(out)[0]
    return float(t[k]), (int(j), float(x[k, j]))

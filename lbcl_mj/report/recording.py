"""Rerun recordings (``.rrd``) of one or more runs, for offline inspection.

Everything goes on one ``sim_time`` timeline (duration, seconds) and is sent in columns
(``send_columns``: one call per signal for the whole run), so recording costs little next to
the run itself. Entity layout, under one root per law (``/alg1``, ``/baseline``, …), colour =
the law's:

    tracking/q/joint{j} [rad], tracking/e/joint{j} [rad], velocity/qd/joint{j} [rad/s]
    input/u/joint{j} [rad/s²], input/tau/joint{j} [N m]
    function/f/joint{j}, function/f_hat/joint{j}                              [rad/s²]
    function/error/on_trajectory, function/error/off_trajectory               [rad/s²]
    learning/theta/norm, learning/theta/layer{l}                              [-]
    learning/log10_stack_lambda_min, learning/stack_rank (laws with a stack only)
    learning/gamma/log10_eig_min, learning/gamma/log10_eig_max
    observer/delta_tilde/joint{j} [rad/s²], observer/r_tilde/joint{j} [rad/s]
    world/<body>: the 3D arm (MuJoCo body poses as transforms, link capsules static)

and, when they differ from the true or commanded ones (a ``[sensing]``, ``[actuation]`` or
``[events]`` model), as point series ("dotted"): ``tracking/q_meas/joint{j}`` [rad],
``velocity/qd_meas/joint{j}`` [rad/s] — what the controller read — and
``input/tau_applied/joint{j}``, ``input/tau_external/joint{j}`` [N m]. A law's joints are
shades of its colour (:func:`shade`), so every line of a view has its own. Shared by every
law: ``/reference/q_d/joint{j}`` [rad] (light, for the viewer's dark theme: Rerun draws no
dashes), the levels ``/levels/log10_lambda_e``, ``/levels/log10_gamma_min``,
``/levels/log10_gamma_max`` (grey), ``/events`` (text at each event's time) and
``/events/marks/<key>`` (an amber marker at each event's time in every time view, on the
view's own scale: :func:`event_marks`).
Rerun's plots have no log axis, so λmin of the stack and Γ's eigenvalues (spanning 1e-12 …
1e4) are recorded as log10 of the value, beside log10 of λ_e and of Γ's bounds. A series a law
does not have (the baseline's stack) or that is undefined throughout is not recorded.

The blueprint opens on one 3D arm per law (tabs, z up, the model's own geoms) above the
events' log, beside tabs of views: per joint, q with q_d and e on its own axis (y range: the
error after the transient); q̇; the true f once with every f̂; the function errors; ‖θ̂‖;
log10 λmin with log10 λ_e; the stack's rank; log10 eig(Γ) with its bounds; u, τ; the
observer — its blueprint and selection panels expanded. The file is written to a
temporary name and renamed when complete, and the recording is headless: no viewer is ever
spawned. Open it with ``rerun FILE.rrd``.
"""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

import mujoco
import numpy as np
import rerun as rr
import rerun.blueprint as rrb

from lbcl_mj.io import atomic_path
from lbcl_mj.laws import LAWS

Array = np.ndarray
_ROUND_GEOMS = (int(mujoco.mjtGeom.mjGEOM_CAPSULE), int(mujoco.mjtGeom.mjGEOM_CYLINDER))
GREY, WHITE = (150, 150, 150), (235, 235, 235)
REFERENCE = (235, 235, 235)  # q_d and the true f: light, seen on the viewer's dark theme

# measured or applied signals beside the true or commanded ones: recorded dotted, if they differ
DOTTED = {
    "tracking/q_meas": ("q_meas", "q"),
    "velocity/qd_meas": ("qd_meas", "qd"),
    "input/tau_applied": ("tau_applied", "tau"),
    "input/tau_external": ("tau_external", None),
}


def dotted_signals(series: dict[str, Array]) -> Iterator[tuple[str, Array]]:
    """(entity path, values) of the measured and applied signals that differ from the true
    and commanded ones (none for an exact run)."""
    n = series["q"].shape[1]
    for path, (key, twin) in DOTTED.items():
        if key not in series:
            continue
        v = series[key]
        same = np.all(v == 0.0) if twin is None else np.array_equal(v, series[twin])
        if not same:
            for j in range(n):
                yield f"{path}/joint{j + 1}", v[:, j]


def _log10(v: Array) -> Array:
    """log10 of a positive series; NaN where it is ≤ 0 or undefined."""
    out = np.full(len(v), np.nan)
    ok = np.isfinite(v) & (v > 0)
    out[ok] = np.log10(v[ok])
    return out


def _scalar_signals(series: dict[str, Array], n_layers: int) -> Iterator[tuple[str, Array]]:
    """(entity path below the law root, values) for every recorded scalar signal."""
    n = series["q"].shape[1]
    per_joint = {
        "tracking/q": "q",
        "tracking/e": "e",
        "velocity/qd": "qd",
        "input/u": "u",
        "input/tau": "tau",
        "function/f": "f",
        "function/f_hat": "f_hat",
        "observer/delta_tilde": "delta_tilde",
        "observer/r_tilde": "r_tilde",
    }
    for path, key in per_joint.items():
        for j in range(n):
            yield f"{path}/joint{j + 1}", series[key][:, j]
    yield "function/error/on_trajectory", np.linalg.norm(series["f"] - series["f_hat"], axis=1)
    yield "function/error/off_trajectory", series["f_off_err"]
    yield "learning/theta/norm", series["theta_norm"]
    for layer in range(n_layers):
        yield f"learning/theta/layer{layer}", series["theta_layer_norm"][:, layer]
    yield "learning/log10_stack_lambda_min", _log10(series["stack_lambda_min"])
    yield "learning/stack_rank", series["stack_rank"]
    yield "learning/gamma/log10_eig_min", _log10(series["gamma_eig_min"])
    yield "learning/gamma/log10_eig_max", _log10(series["gamma_eig_max"])


def shade(rgb, j: int, n: int) -> tuple[int, int, int]:
    """The law's colour for joint ``j`` of ``n``: joint 1 as it is, the last one lightened
    half way to white — the joints of a law told apart within a view, the law still by hue."""
    mix = 0.5 * j / max(n - 1, 1)
    return tuple(round(c + (255 - c) * mix) for c in rgb)


def _joint(path: str) -> int | None:
    """The 0-based joint of a per-joint entity path (``…/joint2`` → 1), else None."""
    tail = path.rsplit("/", 1)[-1]
    return int(tail[5:]) - 1 if tail.startswith("joint") and tail[5:].isdigit() else None


def _send(rec, entity: str, style, time, values: Array) -> None:
    rec.log(entity, style, static=True)
    rec.send_columns(entity, indexes=time, columns=rr.Scalars.columns(scalars=values))


def _log_signals(rec: rr.RecordingStream, root: str, series: dict[str, Array], law: str) -> int:
    time = [rr.TimeColumn("sim_time", duration=series["t"])]
    rgb, n = (LAWS[law].rgb if law in LAWS else WHITE), series["q"].shape[1]

    def color(path: str) -> list:
        j = _joint(path)
        return [rgb if j is None else shade(rgb, j, n)]

    count = 0
    for path, values in _scalar_signals(series, series["theta_layer_norm"].shape[1]):
        if not np.any(np.isfinite(values)):
            continue  # a quantity the law does not have (the baseline's stack): no NaN series
        style = rr.SeriesLines(colors=color(path), names=f"{law} {path}")
        _send(rec, f"{root}/{path}", style, time, values)
        count += 1
    for path, values in dotted_signals(series):
        style = rr.SeriesPoints(
            colors=color(path), names=f"{law} {path}", markers="circle", marker_sizes=[1.0]
        )
        _send(rec, f"{root}/{path}", style, time, values)
        count += 1
    return count


def _log_shared(rec, series: dict[str, Array], levels: dict[str, float]) -> int:
    """The reference q_d (the same for every law) and the constant levels, once."""
    time = [rr.TimeColumn("sim_time", duration=series["t"])]
    count = 0
    for j in range(series["x_d"].shape[1]):
        style = rr.SeriesLines(colors=[REFERENCE], names=f"q_d joint {j + 1}", widths=[1.5])
        _send(rec, f"/reference/q_d/joint{j + 1}", style, time, series["x_d"][:, j])
        count += 1
    for name, value in levels.items():
        style = rr.SeriesLines(colors=[GREY], names=name, widths=[0.75])
        _send(rec, f"/levels/{name}", style, time, np.full(len(series["t"]), np.log10(value)))
        count += 1
    return count


def body_poses(model: mujoco.MjModel, q: Array) -> tuple[Array, Array]:
    """World positions [m] and quaternions (w, x, y, z) of every body at each recorded q."""
    data = mujoco.MjData(model)
    pos, quat = np.empty((len(q), model.nbody, 3)), np.empty((len(q), model.nbody, 4))
    for k, qk in enumerate(q):
        data.qpos[:] = qk
        mujoco.mj_kinematics(model, data)
        pos[k], quat[k] = data.xpos, data.xquat
    return pos, quat


def _log_arm(rec: rr.RecordingStream, root: str, model: mujoco.MjModel, series) -> None:
    """Static link capsules in body frames, and body poses over time."""
    time = [rr.TimeColumn("sim_time", duration=series["t"])]
    pos, quat = body_poses(model, series["q"])
    rec.log(f"{root}/world", rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)  # MuJoCo's z up
    for b in range(1, model.nbody):
        name = mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_BODY, b) or f"body{b}"
        entity = f"{root}/world/{name}"
        rec.send_columns(
            entity,
            indexes=time,
            columns=rr.Transform3D.columns(
                translation=pos[:, b], quaternion=quat[:, b][:, [1, 2, 3, 0]]
            ),
        )
        for g in np.flatnonzero(model.geom_bodyid == b):
            shape = _geom(model, g)
            if shape is not None:
                rec.log(f"{entity}/geom{g}", shape, static=True)


def _geom(model: mujoco.MjModel, g: int):
    """A MuJoCo geom in its body's frame as a Rerun archetype — capsules and cylinders,
    boxes, spheres and ellipsoids, meshes — with its colour; None for a plane or a height
    field (the scene's, not the arm's)."""
    kind = int(model.geom_type[g])
    if kind in _ROUND_GEOMS:
        return _capsule(model, g)
    w, x, y, z = model.geom_quat[g]
    at = {
        "centers": [model.geom_pos[g]],
        "quaternions": [[x, y, z, w]],
        "colors": [_rgba(model, g)],
    }
    size = model.geom_size[g]
    if kind == int(mujoco.mjtGeom.mjGEOM_BOX):
        return rr.Boxes3D(half_sizes=[size], **at)
    if kind == int(mujoco.mjtGeom.mjGEOM_SPHERE):
        return rr.Ellipsoids3D(half_sizes=[[size[0]] * 3], fill_mode="solid", **at)
    if kind == int(mujoco.mjtGeom.mjGEOM_ELLIPSOID):
        return rr.Ellipsoids3D(half_sizes=[size], fill_mode="solid", **at)
    if kind == int(mujoco.mjtGeom.mjGEOM_MESH):
        m = model.geom_dataid[g]
        v0, nv = model.mesh_vertadr[m], model.mesh_vertnum[m]
        f0, nf = model.mesh_faceadr[m], model.mesh_facenum[m]
        R = np.zeros(9)
        mujoco.mju_quat2Mat(R, model.geom_quat[g])
        verts = model.mesh_vert[v0 : v0 + nv] @ R.reshape(3, 3).T + model.geom_pos[g]
        return rr.Mesh3D(
            vertex_positions=verts,
            triangle_indices=model.mesh_face[f0 : f0 + nf],
            albedo_factor=_rgba(model, g),
        )
    return None


def _rgba(model: mujoco.MjModel, g: int) -> Array:
    return (np.clip(model.geom_rgba[g], 0, 1) * 255).astype(np.uint8)


def _capsule(model: mujoco.MjModel, g: int) -> rr.Capsules3D:
    """A MuJoCo capsule (centred, axis = local z) as Rerun's (starts at origin, along +z)."""
    radius, half = model.geom_size[g, 0], model.geom_size[g, 1]
    R = np.zeros(9)
    mujoco.mju_quat2Mat(R, model.geom_quat[g])
    start = model.geom_pos[g] - R.reshape(3, 3)[:, 2] * half
    w, x, y, z = model.geom_quat[g]
    rgba = (np.clip(model.geom_rgba[g], 0, 1) * 255).astype(np.uint8)
    return rr.Capsules3D(
        lengths=[2 * half],
        radii=[radius],
        translations=[start],
        quaternions=[[x, y, z, w]],
        colors=[rgba],
    )


EVENT = (255, 176, 0)  # the events' markers: amber, seen on the dark theme beside every line


def event_marks(
    first: dict[str, Array], events: list[tuple[float, str]], levels: dict[str, float]
) -> dict[str, Array]:
    """Where each event's marker sits in each kind of view (``/events/marks/<key>``, the
    values at the events' times): on q_d, on the first law's q̇, f and ‖θ̂‖, on the log10
    levels, and at 0 in the views of errors and differences; {} without events."""
    if not events:
        return {}
    t = np.array([time for time, _ in events])
    at = lambda v: np.interp(t, first["t"], v)  # noqa: E731
    marks = {"zero": np.zeros(len(t)), "theta": at(first["theta_norm"])}
    for j in range(first["q"].shape[1]):
        marks[f"q/joint{j + 1}"] = at(first["x_d"][:, j])
        marks[f"qd/joint{j + 1}"] = at(first["qd"][:, j])
        marks[f"f/joint{j + 1}"] = at(first["f"][:, j])
    for name, value in levels.items():
        marks[name] = np.full(len(t), value)
    return marks


def _log_events(rec, events: list[tuple[float, str]], marks: dict[str, Array]) -> None:
    """Each event as text at its time (``/events``) and as a marker in every time view."""
    for t, words in events:
        rec.set_time("sim_time", duration=t)
        rec.log("/events", rr.TextLog(words, level="INFO"))
    if not events:
        return
    time = [rr.TimeColumn("sim_time", duration=[t for t, _ in events])]
    style = rr.SeriesPoints(colors=[EVENT], names="event", markers="down", marker_sizes=[6.0])
    for key, values in marks.items():
        _send(rec, f"/events/marks/{key}", style, time, values)


def _view(name: str, contents: list[str], y: tuple[float, float] | None = None):
    axis = {} if y is None else {"axis_y": rrb.ScalarAxis(range=y)}
    return rrb.TimeSeriesView(name=name, origin="/", contents=contents, **axis)


SETTLED = 5.0  # [s] the tracking error's y range is its size after the start's transient


def settled_range(series: list[dict[str, Array]], j: int) -> tuple[float, float] | None:
    """± 1.2 max |e_j| after :data:`SETTLED` over the laws' runs (the 0.2 rad start would
    otherwise swamp the ±1 mrad the laws differ by); None for a run that ends before it."""
    tails = [s["e"][s["t"] >= SETTLED, j] for s in series]
    tails = [t[np.isfinite(t)] for t in tails if len(t)]
    if not tails or not any(len(t) for t in tails):
        return None
    top = 1.2 * max(float(np.max(np.abs(t))) for t in tails if len(t))
    return (-top, top) if top > 0 else None


def blueprint(
    laws: list[str], n: int, series: list[dict] | None = None, marks: dict | None = None
) -> rrb.Blueprint:
    """Opens on one 3D arm per law (tabs) beside tabs of views (module docstring); the
    blueprint and selection panels open (to switch lines off); ``series``: the laws' runs,
    for the tracking error's y range; ``marks``: the events' markers (:func:`event_marks`),
    each in the views of its kind."""
    marks = marks or {}
    laws_each = lambda path: [f"/{law}/{path}" for law in laws]  # noqa: E731

    def each(path: str, mark: str = "zero") -> list[str]:
        return laws_each(path) + ([f"/events/marks/{mark}"] if mark in marks else [])

    tracking = []
    for j in range(1, n + 1):
        y = settled_range(series, j - 1) if series else None
        tracking += [
            _view(
                f"joint {j}: q (law colour, measured dotted), q_d (light) [rad]",
                [
                    *each(f"tracking/q/joint{j}", f"q/joint{j}"),
                    *laws_each(f"tracking/q_meas/joint{j}"),
                    f"/reference/q_d/joint{j}",
                ],
            ),
            _view(
                f"joint {j}: tracking error e [rad]" + (" (after the transient)" if y else ""),
                each(f"tracking/e/joint{j}"),
                y,
            ),
        ]
    velocity = [
        _view(
            f"joint {j}: q̇ (measured dotted) [rad/s]",
            [
                *each(f"velocity/qd/joint{j}", f"qd/joint{j}"),
                *laws_each(f"velocity/qd_meas/joint{j}"),
            ],
        )
        for j in range(1, n + 1)
    ]
    function = [
        _view(
            f"joint {j}: f (true, along {laws[0]}'s run), f̂ per law [rad/s²]",
            [f"/{laws[0]}/function/f/joint{j}", *each(f"function/f_hat/joint{j}", f"f/joint{j}")],
        )
        for j in range(1, n + 1)
    ] + [_view("‖f − f̂‖ along the run, e_OT(t) off it [rad/s²]", each("function/error/**"))]
    learning = [
        _view("‖θ̂‖ and per layer [-]", each("learning/theta/**", "theta")),
        _view(
            "log10 λmin(Σ Φ′ᵢᵀΦ′ᵢ), log10 λ_e (grey)",
            [
                *each("learning/log10_stack_lambda_min", "log10_lambda_e"),
                "/levels/log10_lambda_e",
            ],
        ),
        _view("rank of the stack (0 … ρ)", each("learning/stack_rank")),
        _view(
            "log10 eig(Γ) min, max; log10 of Γ's bounds (grey)",
            [
                *each("learning/gamma/**", "log10_gamma_min"),
                "/levels/log10_gamma_min",
                "/levels/log10_gamma_max",
            ],
        ),
    ]
    other = [
        _view("u [rad/s²]", each("input/u/**")),
        _view(
            "τ, applied and external (dotted) [N m]",
            [
                *each("input/tau/**"),
                *laws_each("input/tau_applied/**"),
                *laws_each("input/tau_external/**"),
            ],
        ),
        _view("observer: Δ̃ [rad/s²], r̃ [rad/s]", each("observer/**")),
    ]
    arms = [rrb.Spatial3DView(name=f"arm ({law})", origin=f"/{law}/world") for law in laws]
    return rrb.Blueprint(
        rrb.Horizontal(
            rrb.Vertical(
                rrb.Tabs(*arms),
                rrb.TextLogView(name="events", origin="/events"),
                row_shares=[4, 1],
            ),
            rrb.Tabs(
                rrb.Grid(*tracking, name="tracking"),
                rrb.Grid(*velocity, name="velocity"),
                rrb.Grid(*function, name="f and f̂"),
                rrb.Grid(*learning, name="learning"),
                rrb.Grid(*other, name="input, observer"),
            ),
            column_shares=[1, 2],
        ),
        rrb.BlueprintPanel(state="expanded"),
        rrb.SelectionPanel(state="expanded"),
        rrb.TimePanel(state="expanded"),
    )


def levels_of(sc) -> dict[str, float]:
    """λ_e and Γ's bounds of a scenario, the recording's reference levels."""
    g = sc.gains
    return {
        "lambda_e": sc.metrics.lambda_e,
        "gamma_min": g.Gamma_lambda_min,
        "gamma_max": g.Gamma_lambda_max,
    }


def write_recording(
    path: str | Path,
    runs: dict[str, tuple[mujoco.MjModel, dict]],
    levels: dict[str, float] | None = None,
    name: str = "lbcl-mj",
    events: list[tuple[float, str]] = (),
) -> int:
    """Record ``{law: (mujoco model, series)}`` into ``path``; ``levels``: λ_e and Γ's
    bounds (``lambda_e``, ``gamma_min``, ``gamma_max``) drawn as log10 lines; ``name``: the
    recording's (scenario and seed); ``events``: (t [s], words), logged as text at their time
    (``/events``); return the number of signals."""
    laws = list(runs)
    first = next(iter(runs.values()))[1]
    logs = {f"log10_{k}": v for k, v in (levels or {}).items() if v and v > 0}
    with atomic_path(path, suffix=".rrd") as tmp:
        rec = rr.RecordingStream("lbcl_mj")
        rec.save(str(tmp))
        rec.send_recording_name(name)
        count = _log_shared(rec, first, logs)
        for law, (model, series) in runs.items():
            count += _log_signals(rec, f"/{law}", series, law)
            _log_arm(rec, f"/{law}", model, series)
        marks = event_marks(first, list(events), logs)
        _log_events(rec, list(events), marks)
        every = [series for _, series in runs.values()]
        rec.send_blueprint(blueprint(laws, first["q"].shape[1], every, marks))
        rec.disconnect()
    return count

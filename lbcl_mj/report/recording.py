"""Rerun recordings (``.rrd``) of one or more runs, for offline inspection.

Everything goes on one ``sim_time`` timeline (duration, seconds) and is sent in columns
(``send_columns``: one call per signal for the whole run), so recording costs little next to
the run itself. Entity layout, under one root per law (``/alg1``, ``/baseline``, …):

    tracking/q/joint{j}, tracking/q_d/joint{j}, tracking/e/joint{j}          [rad]
    velocity/qd/joint{j}                                                      [rad/s]
    input/u/joint{j} [rad/s²], input/tau/joint{j} [N m]
    when they differ from the true ones (a [sensing], [actuation] or [events] model), dotted
    (a point series): tracking/q_meas/joint{j} [rad], velocity/qd_meas/joint{j} [rad/s] — what
    the controller read — and input/tau_applied/joint{j}, input/tau_external/joint{j} [N m]
    function/f/joint{j}, function/f_hat/joint{j}                              [rad/s²]
    function/error/on_trajectory, function/error/off_trajectory               [rad/s²]
    learning/theta/norm, learning/theta/layer{l}, learning/stack_lambda_min, learning/stack_rank,
    learning/gamma/eig_min, learning/gamma/eig_max
    observer/delta_tilde/joint{j} [rad/s²], observer/r_tilde/joint{j} [rad/s]
    world/<body>: the 3D arm (MuJoCo body poses as transforms, link capsules static)

The file is written to a temporary name and renamed when complete, and the recording is
headless: no viewer is ever spawned. Open it with ``rerun FILE.rrd``.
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
GROUPS = (
    ("tracking", "tracking: q, q_d, e [rad] (measured q dotted)"),
    ("velocity", "velocity: q̇ [rad/s] (measured dotted)"),
    ("input", "input: u [rad/s²], τ [N m]"),
    ("function", "f, f̂ and ‖f − f̂‖ [rad/s²]"),
    ("learning", "‖θ̂‖, λmin(ΣΦ′ᵀΦ′), eig(Γ)"),
    ("observer", "observer errors Δ̃ [rad/s²], r̃ [rad/s]"),
)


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


def _scalar_signals(series: dict[str, Array], n_layers: int) -> Iterator[tuple[str, Array]]:
    """(entity path below the law root, values) for every recorded scalar signal."""
    n = series["q"].shape[1]
    per_joint = {
        "tracking/q": "q",
        "tracking/q_d": "x_d",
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
    yield "learning/stack_lambda_min", series["stack_lambda_min"]
    yield "learning/stack_rank", series["stack_rank"]
    yield "learning/gamma/eig_min", series["gamma_eig_min"]
    yield "learning/gamma/eig_max", series["gamma_eig_max"]


def _log_signals(rec: rr.RecordingStream, root: str, series: dict[str, Array], law: str) -> int:
    time = [rr.TimeColumn("sim_time", duration=series["t"])]
    count = 0
    for path, values in _scalar_signals(series, series["theta_layer_norm"].shape[1]):
        entity = f"{root}/{path}"
        rec.log(
            entity,
            rr.SeriesLines(
                colors=[LAWS[law].rgb if law in LAWS else (0, 0, 0)], names=f"{law} {path}"
            ),
            static=True,
        )
        rec.send_columns(entity, indexes=time, columns=rr.Scalars.columns(scalars=values))
        count += 1
    for path, values in dotted_signals(series):
        entity = f"{root}/{path}"
        rec.log(
            entity,
            rr.SeriesPoints(
                colors=[LAWS[law].rgb if law in LAWS else (0, 0, 0)],
                names=f"{law} {path}",
                markers="circle",
                marker_sizes=[1.0],
            ),
            static=True,
        )
        rec.send_columns(entity, indexes=time, columns=rr.Scalars.columns(scalars=values))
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
            if int(model.geom_type[g]) in _ROUND_GEOMS:
                rec.log(f"{entity}/geom{g}", _capsule(model, g), static=True)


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


def blueprint(laws: list[str]) -> rrb.Blueprint:
    """Opens on: the 3D arm of the first law beside one time-series view per signal group."""
    views = [
        rrb.TimeSeriesView(name=title, origin="/", contents=[f"/{law}/{group}/**" for law in laws])
        for group, title in GROUPS
    ]
    return rrb.Blueprint(
        rrb.Horizontal(
            rrb.Spatial3DView(name=f"arm ({laws[0]})", origin=f"/{laws[0]}/world"),
            rrb.Grid(*views),
            column_shares=[1, 2],
        ),
        collapse_panels=True,
    )


def write_recording(path: str | Path, runs: dict[str, tuple[mujoco.MjModel, dict]]) -> int:
    """Record ``{law: (mujoco model, series)}`` into ``path``; return the number of signals."""
    laws = list(runs)
    with atomic_path(path, suffix=".rrd") as tmp:
        rec = rr.RecordingStream("lbcl_mj")
        rec.save(str(tmp))
        count = 0
        for law, (model, series) in runs.items():
            count += _log_signals(rec, f"/{law}", series, law)
            _log_arm(rec, f"/{law}", model, series)
        rec.send_blueprint(blueprint(laws))
        rec.disconnect()
    return count

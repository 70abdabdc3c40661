"""What happens to the plant during a run: an external disturbance torque, a payload change.

The ``[events]`` section of a scenario (nothing by default, and then bit for bit the plain run):

- **a disturbance** d(t), an external joint torque the controller does not know, held over each
  control period from t_k (ZOH, as the motors' τ) and added to MuJoCo's ``qfrc_applied``, so no
  motor limit clips it: ``"step"`` d = A for t ∈ [t_on, t_off), ``"sine"``
  d = A sin(2π f (t − t_on)) there (``events.disturbance_torque`` A per joint [N m],
  ``disturbance_start``, ``disturbance_stop``, ``disturbance_hz``). f is unchanged; the arm
  receives u_applied = M⁻¹ (τ_applied + d), which the record keeps (``tau_external`` = d) and
  the truth check uses.
- **a payload**: a point mass fixed to one body from ``events.payload_time`` on
  (``payload_mass``, ``payload_body``, ``payload_pos``; plant/payload.py). The plant takes the
  loaded model's inertial fields at the first control step at or after that time; the truth
  of the loaded arm scores every step from there, so "the truth f" is always f of the moment.
  The input map stays the arm's true one (τ = M(q) u with the loaded M): what changes is f
  alone, as the theory's ẍ = f + u needs (docs/decisions.md, "Events").
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import mujoco
import numpy as np

Array = np.ndarray


class Events(NamedTuple):
    """The disturbance of a run, per control step (the compiled step reads it)."""

    active: bool  # False: no disturbance
    torque: Array  # (K, n) external joint torque d(t_k) [N m]


def no_events(n: int = 1) -> Events:
    return Events(False, np.zeros((1, n)))


def disturbance(cfg, t: Array, n: int) -> Array:
    """d(t) of an ``[events]`` section at the times ``t`` (K,), (K, n) [N m]."""
    if cfg.disturbance == "none":
        return np.zeros((len(t), n))
    A = np.asarray(cfg.disturbance_torque, dtype=float)
    stop = math.inf if cfg.disturbance_stop is None else cfg.disturbance_stop
    on = ((t >= cfg.disturbance_start) & (t < stop)).astype(float)[:, None]
    if cfg.disturbance == "step":
        return on * A
    return on * A * np.sin(2 * math.pi * cfg.disturbance_hz * (t - cfg.disturbance_start))[:, None]


def events_for(sc, n: int, steps: int) -> Events:
    """The disturbance of scenario ``sc`` for n joints and ``steps`` control steps."""
    if sc.events.disturbance == "none":
        return no_events(n)
    return Events(True, disturbance(sc.events, np.arange(steps) * sc.sim.control_dt, n))


@dataclass(frozen=True)
class PayloadChange:
    """A payload from control step ``k`` on: the loaded model, its truth, f at X_OT."""

    k: int  # the first control step with the payload
    model: mujoco.MjModel
    truth: object  # plant.kinds.Truth of the loaded arm
    f_ot: Array  # (P, n) the loaded arm's f at the off-trajectory points


def change_step(t: float, dt: float) -> int:
    """The first control step at or after t [s]."""
    return math.ceil(t / dt - 1e-9)


def event_time(sc) -> float | None:
    """The time of the run's event, the one its recovery is measured from: the payload's, else
    the disturbance's start; None without either."""
    ev = sc.events
    if ev.payload_mass > 0:
        return ev.payload_time
    return ev.disturbance_start if ev.disturbance != "none" else None

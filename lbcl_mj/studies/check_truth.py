"""``lbcl-mj check-truth``: does the ground truth describe the plant? Both checks on a model.

- random states inside the joint ranges (``plant/check.check_random_states``);
- the states along a short closed-loop run (baseline law) on a sum of sines around the middle
  of each joint's range, inside it, at the model's own physics step and a control period of
  the whole number of those steps nearest above 10 ms (:func:`check_along_run`) — or, with a
  scenario (``check-truth --scenario``), along that scenario's own run: its integrator, steps,
  reference and start, so the physics checked is the physics it will run
  (:func:`check_along_scenario`).

Each gives the largest residual max_j |q̈_MuJoCo − (f + u)|_j, where, and why
(``plant/check.diagnose``).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from lbcl_mj.plant import compile_model, open_plant
from lbcl_mj.plant.check import TruthCheck, check_random_states, diagnose
from lbcl_mj.plant.intake import ArmInfo
from lbcl_mj.runs import run, whole
from lbcl_mj.scenario import (
    InitialConfig,
    MetricsConfig,
    PlantConfig,
    ReferenceConfig,
    Scenario,
    SimConfig,
)
from lbcl_mj.scenario.fit import fit_to_model

CONTROL_DT = 0.01  # [s] the check's control period is the first whole number of steps ≥ this


def check_reference(info: ArmInfo, path: str | Path, duration: float) -> Scenario:
    """A sum of sines inside every joint's range, and the scenario that runs it."""
    lo = np.where(info.limited, info.ranges[:, 0] + info.margins, -1.0)
    hi = np.where(info.limited, info.ranges[:, 1] - info.margins, 1.0)
    mid = np.where(info.limited, 0.5 * (lo + hi), 0.0)
    amp = np.where(info.limited, np.minimum(0.3, 0.2 * (hi - lo)), 0.3)
    phase = 0.5 * np.pi * np.arange(info.n)
    q0 = mid + amp * np.sin(phase)
    dt = info.timestep
    control_dt = dt * max(1, math.ceil(CONTROL_DT / dt - 1e-9))  # whole physics steps
    return Scenario(
        name="check-truth",
        law="baseline",
        sim=SimConfig(duration=max(duration, 2 * control_dt), control_dt=control_dt),
        plant=PlantConfig(kind="arm", model=str(Path(path).resolve())),
        reference=ReferenceConfig(
            label="check",
            amplitude=amp.tolist(),
            omega=[0.8] * info.n,
            phase=phase.tolist(),
            offset=mid.tolist(),
        ),
        initial=InitialConfig(q=q0.tolist(), qd=[0.0] * info.n),
        metrics=MetricsConfig(
            offtraj_low=[*lo, *[-1.0] * info.n],
            offtraj_high=[*hi, *[1.0] * info.n],
            offtraj_points=10,
        ),
        source=str(path),
    )


@dataclass(frozen=True)
class Integration:
    """The integration rule along the check's run: worst |Δq̇/dt − q̈| over max(1, |q̈|)."""

    gap: float  # [rad/s²]
    relative: float  # [-]
    tolerance: float
    cause: str | None


def check_along_run(path: str | Path, duration: float = 10.0) -> tuple[TruthCheck, Integration]:
    """The closed-loop check (module docstring), and the integration rule along it."""
    sc = check_reference(compile_model(path).info, path, duration)
    return _along(fit_to_model(sc, str(path)), path)


def check_along_scenario(sc: Scenario, duration: float = 10.0) -> tuple[TruthCheck, Integration]:
    """The closed-loop check and the integration rule on the physics a scenario will run: its
    model, integrator, physics and control steps, reference and start — the baseline law, the
    first ``duration`` seconds (the whole run when shorter)."""
    short = dataclasses.replace(
        sc,
        law="baseline",
        sim=dataclasses.replace(sc.sim, duration=min(duration, sc.sim.duration)),
    )
    return _along(short, sc.model_path())


def _along(sc: Scenario, path: str | Path) -> tuple[TruthCheck, Integration]:
    """Run ``sc`` and find the worst state of the truth rule along it, and why."""
    result = whole(run(sc)[0])
    s, m = result.series, result.metrics
    k = int(np.nanargmax(s["truth_residual"] / s["truth_scale"]))
    physics = {"physics_dt": sc.sim.physics_dt, "integrator": sc.sim.integrator}
    with open_plant("arm", path, **physics) as arm:
        arm.sim.reset(s["q"][k], s["qd"][k])
        arm.sim.apply(s["tau"][k])
        reasons = diagnose(arm.truth, arm.sim, s["tau"][k])
        cond = float(np.linalg.cond(arm.sim.mass_matrix()))
    size = float(np.max(np.abs(s["qacc"][k])))
    check = TruthCheck(
        float(s["truth_residual"][k]), s["q"][k], s["qd"][k], s["u"][k], reasons, size, cond
    )
    gap = Integration(
        m["integration_gap_max"],
        m["integration_gap_rel_max"],
        m["integration_tolerance"],
        m["integration_cause"],
    )
    return check, gap


def check_truth(
    path: str | Path,
    *,
    states: int = 200,
    qd_max: float = 3.0,
    u_max: float = 20.0,
    duration: float = 10.0,
    scenario: Scenario | None = None,
) -> tuple[TruthCheck, TruthCheck, Integration]:
    """(the random-state check, the check along a run, the integration rule along it) of the
    model at ``path`` — along the check's own run, or along ``scenario``'s (its physics)."""
    rand = check_random_states(path, states, qd_max=qd_max, u_max=u_max)
    if scenario is None:
        along, gap = check_along_run(path, duration)
    else:
        along, gap = check_along_scenario(scenario, duration)
    return rand, along, gap

"""The feedback-margin map (``lbcl-mj margin-study``): how much delay the filtered-error loop
takes before it, not learning, breaks — the analytic margins beside the simulated outcome.

With f̂ = f the controller of eq. u leaves the tracking error e = x − x_d a double integrator
under PD feedback, ë = −K_d ė − K_p e with K_d = k1 + α1 and K_p = k1 α1 + 1 (eqs. error,
resError, u). Two figures of that loop per k1 and delay d (control steps of dt):

- :func:`phase_margin`: the continuous loop L(s) = (K_d s + K_p) e^{−sτ} / s² with τ = d·dt
  plus half a step for the zero-order hold: PM = atan(K_d ω_c / K_p) − ω_c τ at the gain
  crossover ω_c⁴ = K_d² ω_c² + K_p² [degrees];
- :func:`spectral_radius`: the exact discrete loop — the double integrator sampled with a
  zero-order hold at dt, u_k = −K_p e_{k−d} − K_d ė_{k−d} — the largest |eigenvalue| of its
  closed-loop matrix (the state augmented with the d commands in flight); > 1 is unstable,
  and the angle of that eigenvalue is the frequency it oscillates at.

The study runs each law on a scenario (default the arm's circle) for every k1 × sensing delay,
and reports per law the simulated outcome — diverged, a limit cycle (:func:`limit_cycle`: RMS
‖e‖ over the second half above :data:`LIMIT_CYCLE` × the same law's undelayed run at that k1),
the share of torque-saturated steps, and the error ratio — beside the two figures.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from lbcl_mj.scenario import load_scenario
from lbcl_mj.studies.jobs import Job, Workers, collect, run_jobs

Array = np.ndarray
K1 = (10.0, 20.0, 30.0, 40.0, 60.0)  # [1/s]: the paper's 40 among them
DELAYS = (0, 1, 2, 3)  # [control steps]
LAWS = ("alg1", "baseline", "rbf_cl")
LIMIT_CYCLE = 5.0  # a limit cycle: second-half RMS ‖e‖ above this × the undelayed run's [-]
CYCLE_FLOOR = 0.01  # … and above this share of the reference's RMS size [-]
SCENARIO = "arm/circular"


def pd_gains(k1: float, alpha1: float) -> tuple[float, float]:
    """(K_p, K_d) of the error loop the controller leaves with f̂ = f."""
    return k1 * alpha1 + 1.0, k1 + alpha1


def phase_margin(kp: float, kd: float, delay_s: float) -> float:
    """The phase margin [degrees] of L(s) = (K_d s + K_p) e^{−s·delay} / s²."""
    w2 = 0.5 * (kd * kd + math.sqrt(kd**4 + 4.0 * kp * kp))
    w = math.sqrt(w2)
    return math.degrees(math.atan2(kd * w, kp) - w * delay_s)


def crossover(kp: float, kd: float) -> float:
    """The gain crossover ω_c [rad/s] of the PD loop."""
    return math.sqrt(0.5 * (kd * kd + math.sqrt(kd**4 + 4.0 * kp * kp)))


def closed_loop(kp: float, kd: float, dt: float, delay: int) -> Array:
    """The discrete closed-loop matrix of one error coordinate: state [e, ė, u_{k−d} …
    u_{k−1}], the double integrator sampled with a zero-order hold at ``dt``."""
    A = np.array([[1.0, dt], [0.0, 1.0]])
    B = np.array([0.5 * dt * dt, dt])
    K = np.array([kp, kd])
    if delay == 0:
        return A - np.outer(B, K)
    size = 2 + delay
    M = np.zeros((size, size))
    M[:2, :2] = A
    M[:2, 2] = B  # the oldest command in flight is applied now
    for i in range(2, size - 1):
        M[i, i + 1] = 1.0  # the commands move one step along
    M[size - 1, :2] = -K  # the command computed now enters the queue
    return M


def spectral_radius(kp: float, kd: float, dt: float, delay: int) -> tuple[float, float]:
    """(largest |eigenvalue|, its frequency [Hz]) of :func:`closed_loop`."""
    lam = np.linalg.eigvals(closed_loop(kp, kd, dt, delay))
    top = lam[np.argmax(np.abs(lam))]
    return float(abs(top)), float(abs(np.angle(top)) / (2 * math.pi * dt))


@dataclass(frozen=True, kw_only=True)
class MarginMap:
    scenario: str
    seeds: list[int]
    k1: tuple[float, ...]
    delays: tuple[int, ...]
    laws: tuple[str, ...]
    analytic: dict[tuple[float, int], dict[str, float]]  # (k1, d) → margins
    runs: dict[tuple[float, int, str], list[dict[str, Any]]]  # (k1, d, law) → metrics per seed


def analytic_margins(k1: float, alpha1: float, dt: float, delay: int) -> dict[str, float]:
    """Both figures of (k1, d): the phase margin with the hold and the delay, the crossover,
    and the discrete loop's spectral radius and its mode's frequency."""
    kp, kd = pd_gains(k1, alpha1)
    radius, hz = spectral_radius(kp, kd, dt, delay)
    return {
        "kp": kp,
        "kd": kd,
        "crossover_hz": crossover(kp, kd) / (2 * math.pi),
        "phase_margin_deg": phase_margin(kp, kd, (delay + 0.5) * dt),
        "spectral_radius": radius,
        "mode_hz": hz,
    }


def plan(scenario: str, seeds, k1s=K1, delays=DELAYS, laws=LAWS, base=()) -> list[Job]:
    """Every k1 × delay × law × seed; ``base``: changes of every run (``--set``) before them."""
    return [
        Job(scenario, law, s, changes=(*base, ("gains.k1", k1), ("sensing.delay", d)))
        for k1 in k1s
        for d in delays
        for law in laws
        for s in seeds
    ]


def margin_study(
    seeds: list[int],
    workers: Workers = None,
    progress=None,
    scenario: str = SCENARIO,
    k1s=K1,
    delays=DELAYS,
    laws=LAWS,
    changes: Mapping[str, Any] | None = None,
) -> MarginMap:
    """Every law × k1 × sensing delay on ``scenario``, and the analytic map; ``changes``:
    scenario keys set for every run (``--set``, ``--duration``; a key the study varies is the
    study's)."""
    base = tuple((changes or {}).items())
    sc = load_scenario(scenario, dict(base))
    jobs = plan(scenario, seeds, k1s, delays, laws, base)
    results = run_jobs(jobs, workers, progress)

    def key(j: Job) -> tuple:
        c = dict(j.changes)
        return (c["gains.k1"], c["sensing.delay"], j.law)

    runs = collect(jobs, results, key)
    analytic = {
        (k1, d): analytic_margins(k1, sc.gains.alpha1, sc.sim.control_dt, d)
        for k1 in k1s
        for d in delays
    }
    return MarginMap(
        scenario=str(scenario),
        seeds=list(seeds),
        k1=tuple(k1s),
        delays=tuple(delays),
        laws=tuple(laws),
        analytic=analytic,
        runs=runs,
    )


def limit_cycle(run: dict[str, Any], base: dict[str, Any]) -> bool:
    """Whether ``run`` ended in a sustained oscillation of the loop: not diverged, its
    second-half RMS ‖e‖ above :data:`LIMIT_CYCLE` × ``base``'s (the same law and seed without
    the delay or perturbation) and above :data:`CYCLE_FLOOR` of the reference's RMS size — a
    noise floor (1e-3 rad of position noise lifts a 3e-4 rad error to 2e-3) raises the ratio
    but is no cycle."""
    late, nominal = run.get("rms_e_late"), base.get("rms_e_late")
    ratio = run.get("tracking_ratio")
    if run["diverged"] or late is None or not nominal or not ratio:
        return False
    size = run["rms_e"] / ratio  # the reference's RMS size (metrics.tracking_metrics)
    return bool(late > LIMIT_CYCLE * nominal and late > CYCLE_FLOOR * size)


def outcome(runs: list[dict[str, Any]], undelayed: list[dict[str, Any]]) -> dict[str, Any]:
    """The simulated outcome of one cell against the same law's undelayed runs, per seed
    paired: diverged, limit cycles, saturated share, second-half tracking ratio (median)."""
    ratios = [
        m["rms_e_late"] / u["rms_e_late"] if u["rms_e_late"] else math.nan
        for m, u in zip(runs, undelayed, strict=True)
    ]
    diverged = sum(bool(m["diverged"]) for m in runs)
    cycles = sum(limit_cycle(m, u) for m, u in zip(runs, undelayed, strict=True))
    return {
        "n": len(runs),
        "diverged": diverged,
        "limit_cycles": cycles,
        "saturated_share": float(np.median([m["saturated_share"] for m in runs])),
        "error_ratio": float(np.nanmedian(ratios)) if any(np.isfinite(ratios)) else math.nan,
        "rel_f": float(np.median([m["rel_f"] for m in runs])),
    }

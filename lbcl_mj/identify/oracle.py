"""Oracle θ*: the same network fitted offline — the floor of what it can do (eq. theta star).

θ* = argmin_θ L(θ), L(θ) = ∫_Ω (‖f(x) − Φ(x, θ)‖² + σ‖θ‖²) dμ(x) (eq. Loss Function), with the
integral replaced by the mean over a dense sample: uniform points of Ω (the off-trajectory box
of ``metrics``) and the reference trajectory's states [x_d; ẋ_d] at ``oracle.trajectory_points``
times. Solved on the residual [(f − Φ(X, θ)) / √M ; √σ θ] with its analytic Jacobian
[−Φ′(X, θ) / √M ; √σ I] by the compiled trust-region method of ``identify/trust_region.py``
(scipy's "trf" iteration on the ρ × ρ normal equations), from ``oracle.restarts`` draws of
θ̂(0)'s distribution (``initial.theta_init``) and any warm starts (e.g. the laws' θ̂(T)); the
lowest cost wins. The floors reported beside the laws are Φ(·, θ*)
scored exactly as a law is (D6): on the run's own states, and on the off-trajectory points.
"""

from __future__ import annotations

import os
import queue
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass

import numpy as np

from lbcl_mj.errors import ConfigError
from lbcl_mj.identify.trust_region import Solved, problem, solve
from lbcl_mj.network.init import draw_theta
from lbcl_mj.scenario.fit import box

Array = np.ndarray


@dataclass(frozen=True)
class OracleFit:
    theta: Array  # θ*
    cost: float  # L(θ*) on the training sample
    rms_train: float  # RMS ‖f − Φ(X, θ*)‖ on the training sample
    costs: tuple[float, ...]  # final cost of every start (restarts, then warm starts)
    sigma: float


def fit_threads() -> int:
    """Threads the starts are fitted on: the CPUs this process may run on (the compiled solver
    never holds the GIL); the fits, and so θ*, do not depend on it."""
    return max(1, len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else 1)


def draw_starts(
    net,
    rng: np.random.Generator,
    restarts: int,
    low: float,
    high: float,
    init: str,
    warm_starts: list[Array] | None = None,
) -> list[Array]:
    """The fit's starts: ``restarts`` draws of θ̂(0)'s distribution from ``rng``, then the warm
    starts."""
    drawn = [draw_theta(net, rng, init, low, high) for _ in range(restarts)]
    return drawn + list(warm_starts or [])


def fit_oracle(
    net,
    X: Array,
    F: Array,
    sigma: float,
    rng: np.random.Generator,
    restarts: int = 5,
    low: float = -1.0,
    high: float = 1.0,
    warm_starts: list[Array] | None = None,
    max_nfev: int = 2000,
    init: str = "uniform",
) -> OracleFit:
    """θ* by regularised least squares from several starts (see the module docstring)."""
    if restarts < 1 and not warm_starts:
        raise ConfigError("oracle: need at least one start (restarts ≥ 1 or a warm start)")
    if sigma < 0:
        raise ConfigError(f"oracle: sigma must be ≥ 0, got {sigma}")
    X, F = np.asarray(X, float), np.asarray(F, float)
    starts = draw_starts(net, rng, restarts, low, high, init, warm_starts)
    threads = min(len(starts), fit_threads())
    problems = queue.SimpleQueue()  # one problem (its work arrays) per thread
    for _ in range(threads):
        problems.put(problem(net, X, F, sigma))

    def fit(start: Array) -> Solved:
        pb = problems.get()
        try:
            return solve(pb, start, max_nfev)
        finally:
            problems.put(pb)

    with ThreadPoolExecutor(threads) as pool:  # each start's fit is independent of the others'
        fits = list(pool.map(fit, starts))
    best = min(fits, key=lambda r: r.cost)
    err = F - net.forward(X, best.x)
    return OracleFit(
        theta=best.x,
        cost=float(2.0 * best.cost),
        rms_train=float(np.sqrt(np.mean(np.sum(err * err, axis=1)))),
        costs=tuple(float(2.0 * r.cost) for r in fits),
        sigma=float(sigma),
    )


def training_set(setup, n_omega: int, n_traj: int, rng: np.random.Generator) -> tuple[Array, Array]:
    """Dense samples of Ω (uniform in the off-trajectory box) and of the reference trajectory."""
    sc = setup.scenario
    lo, hi = box(sc, setup.net.n_in)
    omega = rng.uniform(lo, hi, size=(n_omega, setup.net.n_in))
    times = np.linspace(0.0, sc.sim.duration, n_traj)
    traj = np.array([np.concatenate(setup.reference(t)[:2]) for t in times])
    X = np.vstack([omega, traj])
    return X, setup.final_truth(X)


REGIONS = ("omega+trajectory", "trajectory")  # what θ* is fitted on


def oracle_sample(setup, region: str = "omega+trajectory"):
    """(X, F, the generator the starts are then drawn from) of θ* on ``region`` (oracle.REGIONS),
    with the scenario's ``[oracle]`` settings."""
    o = setup.scenario.oracle
    if region not in REGIONS:
        raise ConfigError(f"oracle: region must be one of {REGIONS}, got {region!r}")
    rng = np.random.default_rng(o.seed)
    n_omega = o.omega_points if region == REGIONS[0] else 0
    X, F = training_set(setup, n_omega, max(o.trajectory_points, 1), rng)
    return X, F, rng


def oracle_for(
    setup, warm_starts: list[Array] | None = None, region: str = "omega+trajectory"
) -> OracleFit:
    """θ* for a run's setup, with the scenario's ``[oracle]`` settings, fitted on Ω and the
    reference (the default) or on the reference's states alone (``region = "trajectory"``:
    what any learner can know from data along the curve)."""
    o, init = setup.scenario.oracle, setup.scenario.initial
    X, F, rng = oracle_sample(setup, region)
    return fit_oracle(
        setup.net,
        X,
        F,
        o.sigma,
        rng,
        o.restarts,
        init.theta_low,
        init.theta_high,
        warm_starts,
        init=init.theta_init,
    )


def floors(net, theta: Array, series: dict[str, Array], X_ot: Array, f_ot: Array) -> dict:
    """Φ(·, θ*) scored as a law is (D6): along a run's states, and off the trajectory."""
    X = np.hstack([series["q"], series["qd"]])
    err = series["f"] - net.forward(X, theta)
    off = f_ot - net.forward(X_ot, theta)
    return {
        "oracle_rms_f": float(np.sqrt(np.mean(np.sum(err * err, axis=1)))),
        "oracle_rms_f_offtraj": float(np.mean(np.sqrt(np.sum(off * off, axis=1)))),
    }

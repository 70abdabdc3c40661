"""The simulation loop: one driver for every plant (decision D4).

Per control step k: the plant prepares the input map (M(q) for an arm), the compiled control
step (:func:`lbcl_mj.sim.step.control_step`) measures, controls, observes, records and adapts
and writes τ to the motors; MuJoCo then integrates the plant with τ held for ``control_dt``
(``mj_step`` with ``nstep``), handing back its q̈ at the step's state for the truth check; a
divergence check closes the step. After the loop the truth scores the record
(:mod:`lbcl_mj.scoring`) and :mod:`lbcl_mj.metrics` reduces it (D6).

Python drives, numba computes: one compiled call and two ``mj_step`` calls per control step
(measured: the driver's own cost is a few µs of the ≈ 100 µs step; ``make bench``).
A run that produces a non-finite value, leaves ‖X‖ ≤ max_state, or trips a MuJoCo divergence
warning stops there with ``diverged = True`` and the metrics of the steps it completed; Ctrl-C
stops it cleanly after the current step (``interrupted = True``).
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np
from threadpoolctl import threadpool_limits

from lbcl_mj._jit import compiling, specialized
from lbcl_mj.history import DUE, POLICIES, new_stack
from lbcl_mj.identify.fe import fe_metrics
from lbcl_mj.laws import PLACEMENTS, initial_gain
from lbcl_mj.laws.dither import SHAPES
from lbcl_mj.maxmin import maxmin_refresh
from lbcl_mj.metrics import run_metrics
from lbcl_mj.plant.mujoco_plant import DIVERGENCE_WARNINGS, take_warnings
from lbcl_mj.scoring import prepare_scoring, score
from lbcl_mj.sim import step
from lbcl_mj.sim.setup import Setup

Array = np.ndarray


@dataclass
class RunResult:
    """What one run produced: metrics, the recorded series, θ̂(T), and how it ended."""

    metrics: dict[str, float | int | bool | str | None]
    series: dict[str, Array]
    theta_final: Array
    diverged: bool = False
    reason: str | None = None
    interrupted: bool = False


def divergence_reason(code: int, max_state: float) -> str | None:
    """The words for a step / divergence code of :mod:`lbcl_mj.sim.step`."""
    if code == step.OK:
        return None
    words = {
        step.NONFINITE_U: "non-finite control input",
        step.NONFINITE_X: "non-finite state or weights",
        step.MAX_STATE: f"‖X‖ exceeded sim.max_state = {max_state}",
    }
    return words.get(code) or DIVERGENCE_WARNINGS[code - step.WARNING]


def step_params(setup: Setup) -> step.StepParams:
    sc, g = setup.scenario, setup.scenario.gains
    return step.StepParams(
        sc.sim.control_dt,
        g.alpha1,
        g.alpha2,
        g.k1,
        g.k_delta,
        g.beta,
        setup.gamma1,
        setup.gamma2,
        g.gamma3,
        sc.gain.lambda_min,
        sc.gain.lambda_max,
        sc.projection.theta_bar,
        setup.eps,
        setup.input_sign,
        sc.stack.t_delta,
        sc.observer.delta0,
        sc.observer.r_hat0 != "r0",
        setup.law.prediction == "linearized",
        sc.stack.reevaluate,
        PLACEMENTS.index(sc.dither.placement),
        SHAPES.index(sc.dither.shape),
        sc.stack.refresh,
        POLICIES.index(sc.stack.policy),
        sc.stack.evaluate_at == "current_state",
        sc.metrics.monitor_every,
        sc.metrics.rank_rtol,
        setup.net._act_id,
    )


def _initial_state(setup: Setup, theta0: Array) -> step.LoopState:
    gain = initial_gain(setup.net.rho, setup.scenario.gain.gamma0)
    return step.LoopState(
        np.array(theta0, dtype=float),
        gain.Gamma.copy(),
        gain.Gamma_inv.copy(),
        gain.bounds.copy(),
        np.zeros((5, setup.net.n_out)),
        np.zeros(2, np.int64),
    )


def _record(setup: Setup) -> step.Record:
    K, n, rho = setup.steps, setup.net.n_out, setup.net.rho
    return step.Record(
        np.full((K, len(step.VEC), n), np.nan),
        np.full((K, len(step.SCA)), np.nan),
        np.full((K, rho), np.nan),
    )


def _sample_width(setup: Setup) -> int:
    n, rho = setup.net.n_out, setup.net.rho
    return 5 * n + (0 if setup.scenario.stack.reevaluate else n * rho)


def simulate(setup: Setup, theta0: Array) -> RunResult:
    """Run one scenario with one law from θ̂(0) = ``theta0``; score it; never raise on
    divergence. BLAS runs single-threaded: the matrices are tiny and extra threads only spin
    (measured: a 2-process pool ran 5× slower with the default threads on 2 cores)."""
    with threadpool_limits(limits=1, user_api="blas"):
        sc, plant, K = setup.scenario, setup.plant, setup.steps
        take_warnings()  # a fresh list for this run
        plant.reset(np.array(sc.initial.q), np.array(sc.initial.qd or np.zeros(plant.n)))
        st, rec = _initial_state(setup, theta0), _record(setup)
        stack = new_stack(sc.stack.window, sc.stack.refresh, _sample_width(setup))
        net = setup.net
        args = (
            step_params(setup),
            net.kernel_args(raw=True),
            net.out_scale,
            setup.reference.arrays(),
            plant.io(),
            st,
            stack,
            rec,
        )
        watch = (
            plant.data.qpos,
            plant.data.qvel,
            st.theta,
            sc.sim.max_state,
            plant.warnings(),
            plant.watched,
        )
        refresh = (
            stack,
            sc.stack.refresh,
            st.theta,
            args[1],
            net._act_id,
            net.n_out,
            sc.metrics.rank_rtol,
        )
        with compiling() as compile_time:  # before the clock: wall_s never includes it
            control = specialized(step.control_step, 0, *args)
            diverged = specialized(step.divergence_code, *watch)
            policy = specialized(maxmin_refresh, *refresh) if sc.stack.policy == "maxmin" else None
            prepare_scoring(setup, rec.theta)
        qacc, clock = np.full((K, net.n_out), np.nan), np.full(K + 1, np.nan)
        code, k_done, interrupted = step.OK, 0, False
        clock[0] = time.perf_counter()
        try:
            for k in range(K):
                plant.prepare()
                code = control(k, *args)
                if policy is not None and stack.counters[DUE]:
                    policy(*refresh)  # the stack policy's refresh, marked due by the step
                k_done = k + 1
                if code == step.OK:
                    plant.advance(setup.substeps, qacc[k])
                    code = diverged(*watch)
                clock[k + 1] = time.perf_counter()
                if code != step.OK:
                    break
        except KeyboardInterrupt:
            interrupted = True
        wall = time.perf_counter() - clock[0]
        series = _series(rec, qacc, clock, k_done)
        return _finish(setup, series, st, code, interrupted, wall, compile_time["s"])


def _series(rec: step.Record, qacc: Array, clock: Array, k_done: int) -> dict[str, Array]:
    s = {name: rec.vec[:k_done, i].copy() for i, name in enumerate(step.VEC)}
    s.update({name: rec.sca[:k_done, i].copy() for i, name in enumerate(step.SCA)})
    s["theta"], s["qacc"] = rec.theta[:k_done].copy(), qacc[:k_done].copy()
    s["step_wall"] = np.diff(clock)[:k_done]  # wall time per step [s] (profiling only)
    return s


def _finish(
    setup: Setup,
    series,
    st: step.LoopState,
    code: int,
    interrupted: bool,
    wall: float,
    compile_s: float,
):
    series = score(setup, series)
    sc = setup.scenario
    metrics = run_metrics(series, sc.stack.t_delta, setup.f_ot)
    metrics.update(
        fe_metrics(
            series["t"],
            series["stack_lambda_min"],
            series["stack_rank"],
            sc.metrics.lambda_e,
            setup.net.rho,
            setup.law.concurrent,
        )
    )
    reason = divergence_reason(code, sc.sim.max_state)
    tol = sc.metrics.truth_tolerance
    metrics.update(
        truth_tolerance=tol,
        truth_valid=bool(metrics["truth_residual_max"] <= tol),  # NaN (no q̈ measured): False
        final_theta_norm=float(np.linalg.norm(st.theta)),
        diverged=reason is not None,
        divergence_reason=reason,
        interrupted=interrupted,
        steps=len(series["t"]),
        steps_planned=setup.steps,
        saturated_steps=int(st.flags[step.SATURATED]),
        mujoco_warnings=take_warnings(),  # MuJoCo's own messages (never a MUJOCO_LOG.TXT)
        wall_s=wall,  # the loop alone [s]
        compile_s=compile_s,  # compiling the step, or loading it from numba's cache [s]
    )
    return RunResult(metrics, series, st.theta.copy(), reason is not None, reason, interrupted)

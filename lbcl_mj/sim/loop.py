"""The simulation loop: one driver for every plant (decision D4).

Per control step k: the plant prepares the input map (M(q) for an arm), the compiled control
step (:func:`lbcl_mj.sim.step.control_step`) measures, controls, observes, records and adapts
and writes τ to the motors; MuJoCo then integrates the plant with τ held for ``control_dt``
(``mj_step`` with ``nstep``), handing back its q̈ at the step's state for the truth check; the
divergence check of what it left opens the next step. The loop only records: the truth
scores the record after it (``scoring/truth.py``, called by ``runs.py``).

Python drives, numba computes: one compiled call and two ``mj_step`` calls per control step
(and one divergence check after the last).
A run that produces a non-finite value, leaves ‖X‖ ≤ max_state, or trips a MuJoCo divergence
warning stops there with ``code`` ≠ OK and the record of the steps it completed; Ctrl-C stops
it cleanly after the current step (``interrupted = True``).
"""

from __future__ import annotations

import gc
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass

import numpy as np
from threadpoolctl import threadpool_limits

from lbcl_mj._jit import bundle, compiling, specialized
from lbcl_mj.laws import PLACEMENTS, initial_gain
from lbcl_mj.laws.dither import SHAPES
from lbcl_mj.network.gram import work_size as gram_work_size
from lbcl_mj.network.kernel import work_size
from lbcl_mj.plant.mujoco_plant import DIVERGENCE_WARNINGS, take_warnings
from lbcl_mj.sim import step
from lbcl_mj.sim.actuate import exact
from lbcl_mj.sim.events import no_events
from lbcl_mj.sim.measure import identity
from lbcl_mj.sim.setup import Setup
from lbcl_mj.stack.history import DUE, POLICIES, new_stack
from lbcl_mj.stack.layout import SCA, VEC, sample_width
from lbcl_mj.stack.maxmin import maxmin_refresh

Array = np.ndarray


@dataclass(frozen=True, kw_only=True)
class Simulated:
    """What the loop produced: the record as series (unscored), θ̂(T), and how it ended."""

    series: dict[str, Array]  # the record's columns (stack/layout.py), θ̂, MuJoCo's q̈, step_wall
    theta_final: Array
    code: int  # step.OK, or why the run stopped (divergence_reason)
    interrupted: bool
    saturated_steps: int
    mujoco_warnings: list[str]
    wall_s: float  # the loop alone [s]
    compile_s: float  # compiling the step, or loading it from numba's cache [s]
    step_compiled: bool = False  # numba's own record: this process compiled the step (no cache)


@contextmanager
def collector_paused() -> Iterator[None]:
    """Python's cyclic garbage collector off for the block (as it was, after): the loop
    creates no reference cycles — what it allocates is freed by reference counting — but its
    few thousand small objects per run set off collections that traverse the process's heap
    (a few per cent of a control step). The physics floor of the benchmarks is
    stepped under it too."""
    was = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if was:
            gc.enable()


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
    """The step's constants, by name, from the setup."""
    sc, g, k = setup.scenario, setup.scenario.gains, setup.gains
    return step.StepParams(
        dt=sc.sim.control_dt,
        alpha1=g.alpha1,
        alpha2=g.alpha2,
        k1=g.k1,
        k_delta=g.k_delta,
        beta=k["beta"],
        gamma1=k["gamma1"],
        gamma2=k["gamma2"],
        gamma3=k["gamma3"],
        lam_min=g.Gamma_lambda_min,
        lam_max=g.Gamma_lambda_max,
        theta_bar=sc.projection.theta_bar,
        eps=setup.eps,
        input_sign=setup.input_sign,
        t_delta=sc.stack.t_delta,
        delta0=sc.observer.delta0,
        r_hat0_zero=sc.observer.r_hat0 != "r0",
        residual=setup.law.residual,
        reevaluate=reevaluates(setup),
        placement=PLACEMENTS.index(sc.dither.placement),
        dither_shape=SHAPES.index(sc.dither.shape),
        refresh=sc.stack.refresh,
        policy=POLICIES.index(sc.stack.policy),
        at_current_state=sc.stack.evaluate_at == "current_state",
        exact_acc=sc.stack.acceleration == "exact",
        monitor_every=sc.metrics.monitor_every,
        rank_rtol=sc.metrics.rank_rtol,
        act=setup.net.act_id,
        max_state=sc.sim.max_state,
    )


def cache_misses(fn) -> int:
    """numba's own count of the compiles of ``fn`` this process did instead of a cache load
    (0 when it is not compiled at all)."""
    stats = getattr(fn, "stats", None)
    return sum(stats.cache_misses.values()) if stats is not None else 0


def reevaluates(setup: Setup) -> bool:
    """D5 for this run: the scenario's ``stack.reevaluate``, except for a model whose stack
    stores each sample's Φ′ (a Regressor: Φ′ is fixed, and re-evaluating it calls Python)."""
    return setup.scenario.stack.reevaluate and not getattr(setup.net, "stored", False)


def _initial_state(setup: Setup, theta0: Array) -> step.LoopState:
    gain = initial_gain(setup.net.rho, setup.scenario.gains.Gamma0)
    return step.LoopState(
        theta=np.array(theta0, dtype=float),
        Gamma_inv=gain.Gamma_inv.copy(),
        chol=gain.chol.copy(),
        bounds=gain.bounds.copy(),
        obs=np.zeros((5, setup.net.n_out)),
        flags=np.zeros(2, np.int64),
    )


def _work(setup: Setup, net_args) -> step.Work:
    """The learning step's scratch arrays for a full stack (step.Work)."""
    N, n, rho = setup.scenario.stack.window, setup.net.n_out, setup.net.rho
    return step.Work(
        S=np.zeros((rho, rho)),
        S_ext=np.zeros((rho + 1, rho + 1)),
        gram=np.zeros(gram_work_size(net_args, N)),
        cand=np.zeros((rho, rho)),
        test=np.zeros((rho, rho)),
        power=np.zeros((2, rho)),
        kernel=np.zeros(work_size(net_args, N)),
        phi=np.zeros(N * n),
        jt=np.zeros((rho + 1) * n * N),
        kernel_x=np.zeros(work_size(net_args, 1)),
        phi_x=np.zeros((1, n)),
        jt_x=np.zeros((rho, n, 1)),
        jt_prev=np.zeros((rho, n)),
    )


def _record(setup: Setup) -> step.Record:
    K, n, rho = setup.steps, setup.net.n_out, setup.net.rho
    return step.Record(
        vec=np.full((K, len(VEC), n), np.nan),
        sca=np.full((K, len(SCA)), np.nan),
        theta=np.full((K, rho), np.nan),
    )


def simulate(
    setup: Setup,
    theta0: Array,
    *,
    compile_also: Callable[[Setup], None] | None = None,
) -> Simulated:
    """Run one scenario with one law from θ̂(0) = ``theta0``; never raise on divergence.
    Everything the run needs comes with the setup (sim/setup.build): what the controller
    measures (``setup.sensing``, sim/measure.py; None: exact), what the motors apply
    (``setup.actuation``, sim/actuate.py; None: the command), the disturbance torque
    (``setup.events``, sim/events.py; None: none) and a payload change (``setup.change``, which
    the loop loads at its step); the noise streams are consumed, so a setup serves one run.
    ``compile_also(setup)`` compiles what the caller runs after the loop (the scoring) within
    the same announced and timed compile, before the clock. BLAS runs single-threaded: the
    matrices are tiny and extra threads only spin, which oversubscribes the cores when runs go
    to a pool."""
    with threadpool_limits(limits=1, user_api="blas"):
        sc, plant, K, net = setup.scenario, setup.plant, setup.steps, setup.net
        take_warnings()  # a fresh list for this run
        plant.reset(np.array(sc.initial.q), np.array(sc.initial.qd or np.zeros(plant.n)))
        st, rec = _initial_state(setup, theta0), _record(setup)
        width = sample_width(net.n_out, net.rho, reevaluates(setup))
        stack = new_stack(sc.stack.window, sc.stack.refresh, width)
        raw_net = net.kernel_args(raw=True)  # Φ̃: the laws work on f / s (step.py)
        params, io = step_params(setup), plant.io()
        qacc = np.full((K, net.n_out), np.nan)  # MuJoCo's q̈, per control step
        args = step.StepArgs(
            params,
            raw_net,
            net.out_scale,
            setup.reference.arrays(),
            io,
            setup.sensing or identity(net.n_out),
            setup.actuation or exact(net.n_out),
            setup.events or no_events(net.n_out),
            st,
            stack,
            _work(setup, raw_net),
            rec,
            qacc,
        )
        refresh = (
            stack,
            sc.stack.refresh,
            st.theta,
            raw_net,
            net.act_id,
            net.n_out,
            sc.metrics.rank_rtol,
        )
        misses_before = cache_misses(step.control_step)
        with compiling() as compile_time:  # before the clock: wall_s never includes it
            args = bundle(args)  # one object for the compiled step (_jit.bundle)
            control = specialized(step.control_step, 0, args)
            watch = (io.warnings, io.watched)  # MuJoCo's warnings; the divergent ones
            X = np.concatenate((io.qpos, io.qvel))
            diverged = specialized(step.divergence_code, X, st.theta, params.max_state, *watch)
            maxmin = sc.stack.policy == "maxmin"
            policy = specialized(maxmin_refresh, *refresh) if maxmin else None
            if compile_also is not None:
                compile_also(setup)
        clock = np.full(K + 1, np.nan)
        qvel1 = np.full((K, net.n_out), np.nan)  # q̇ after each control step's first physics step
        code, k_done, interrupted = step.OK, 0, False
        change = setup.change.k if setup.change is not None else -1
        with collector_paused():
            clock[0] = time.perf_counter()
            try:
                for k in range(K):
                    if k == change:
                        plant.load_inertia(setup.change.model)  # the payload (sim/events.py)
                    plant.prepare()
                    code = control(k, args)  # first the divergence check of the last physics
                    if code >= step.DIVERGED:  # step k did not run
                        break
                    if policy is not None and stack.counters[DUE]:
                        policy(*refresh)  # the stack policy's refresh, marked due by the step
                    k_done = k + 1
                    if code == step.OK:
                        plant.advance(setup.substeps, qacc[k], qvel1[k])
                    clock[k + 1] = time.perf_counter()
                    if code != step.OK:
                        break
                else:  # the last physics step: no step follows to check it
                    X = np.concatenate((io.qpos, io.qvel))
                    code = diverged(X, st.theta, params.max_state, *watch)
            except KeyboardInterrupt:
                interrupted = True
            wall = time.perf_counter() - clock[0]
        return Simulated(
            series=_series(rec, qacc, qvel1, clock, k_done),
            theta_final=st.theta.copy(),
            code=code,
            interrupted=interrupted,
            saturated_steps=int(st.flags[step.SATURATED]),
            mujoco_warnings=take_warnings(),  # MuJoCo's own messages (never a MUJOCO_LOG.TXT)
            wall_s=wall,
            compile_s=compile_time["s"],
            step_compiled=cache_misses(step.control_step) > misses_before,
        )


def _series(
    rec: step.Record, qacc: Array, qvel1: Array, clock: Array, k_done: int
) -> dict[str, Array]:
    s = {name: rec.vec[:k_done, i].copy() for i, name in enumerate(VEC)}
    s.update({name: rec.sca[:k_done, i].copy() for i, name in enumerate(SCA)})
    s["theta"], s["qacc"] = rec.theta[:k_done].copy(), qacc[:k_done].copy()
    s["qvel_first"] = qvel1[:k_done].copy()
    s["step_wall"] = np.diff(clock)[:k_done]  # wall time per step [s] (profiling only)
    return s

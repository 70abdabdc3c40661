"""The simulation loop: the controller at the control rate, MuJoCo in between (D4).

One control step k at t_k = k·dt:
  1. read X = [q; q̇]; reference x_d, ẋ_d, ẍ_d; errors e, ė, r (eqs. error, resError);
  2. one batched Φ, Φ′ at X and at every stack point (D5);
  3. u (eq. u); the plant's input map gives τ (= u, or M(q)·u on an arm), clipped to the
     motors' ctrlrange (saturation is counted and reported);
  4. observer output r̃, Δ̂ (E1); the truth f(X) and MuJoCo's q̈ under τ, whose difference
     from f + u is the truth residual recorded every step;
  5. θ̂ ← Euler step of the law (proj, dither D2), Γ⁻¹ ← Euler step of eq. AdaptiveGamma,
     observer ← Euler step, then the sample (X, u, Δ̂) enters the history stack if t ≥ t_Δ;
  6. MuJoCo integrates the plant with τ held for control_dt.
The math lives in pure functions elsewhere; this module only threads the state through.
For the paper plant the same step runs compiled (:mod:`lbcl_mj.sim.engine`, chosen by
``sim.engine``); this loop is the reference it is tested against, and the arm's loop.
A run that produces a non-finite value, leaves ‖X‖ ≤ max_state, or trips a MuJoCo divergence
warning stops there with ``diverged = True`` and the metrics of the steps it completed.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from functools import partial

import numpy as np
from threadpoolctl import threadpool_limits

from lbcl_mj.controller import control_law, tracking_errors
from lbcl_mj.errors import ConfigError
from lbcl_mj.history import HistoryStack
from lbcl_mj.identify.fe import fe_metrics, fe_monitor
from lbcl_mj.laws import (
    GainState,
    dither,
    eig_range,
    initial_gain,
    stack_information,
    stack_residuals,
    step_gain,
    theta_step,
    update_direction,
)
from lbcl_mj.metrics import offtraj_error, run_metrics
from lbcl_mj.observer import (
    ObserverState,
    observer_advance,
    observer_init,
    observer_output,
)
from lbcl_mj.sim import engine
from lbcl_mj.sim.setup import Setup

Array = np.ndarray

SERIES_VECTORS = (
    "q", "qd", "x_d", "e", "u", "tau", "f", "f_hat", "delta_hat", "delta_tilde", "r_tilde"
)  # fmt: skip
SERIES_SCALARS = (
    "t",
    "f_off_err",
    "theta_norm",
    "stack_n",
    "stack_lambda_min",
    "gamma_eig_min",
    "gamma_eig_max",
    "truth_residual",
    "stack_rank",  # rank test of Lemma 1 (iii) on the stack (identify/fe.py)
    "step_wall",  # wall time of the control step and its physics [s] (for profiling only)
)


@dataclass
class RunResult:
    """What one run produced: metrics, the recorded series, θ̂(T), and how it ended."""

    metrics: dict[str, float | int | bool | str | None]
    series: dict[str, Array]
    theta_final: Array
    diverged: bool = False
    reason: str | None = None
    interrupted: bool = False


@dataclass
class LoopState:
    """The only state that changes during a run."""

    theta: Array
    gain: GainState
    stack: HistoryStack
    obs: ObserverState | None = None
    saturated: int = 0


def _allocate(setup: Setup) -> dict[str, Array]:
    K, n = setup.steps, setup.net.n_out
    nbody = setup.plant.model.nbody
    out = {k: np.full((K, n), np.nan) for k in SERIES_VECTORS}
    out.update({k: np.full(K, np.nan) for k in SERIES_SCALARS})
    out["theta_layer_norm"] = np.full((K, len(setup.net.shapes)), np.nan)
    out["body_pos"] = np.full((K, nbody, 3), np.nan)
    out["body_quat"] = np.full((K, nbody, 4), np.nan)
    return out


def _check(setup: Setup, X: Array, theta: Array) -> str | None:
    """Divergence reason after a step, or None."""
    if not (np.all(np.isfinite(X)) and np.all(np.isfinite(theta))):
        return engine.NONFINITE_X
    if float(np.linalg.norm(X)) > setup.scenario.sim.max_state:
        return engine.max_state_reason(setup.scenario.sim.max_state)
    return setup.plant.divergence_warning()


def simulate(setup: Setup, theta0: Array) -> RunResult:
    """Run one scenario with one law from θ̂(0) = ``theta0``.

    Never raises on divergence, and a Ctrl-C stops the run cleanly with the steps done so far
    (``interrupted = True``). BLAS runs single-threaded inside: the matrices are tiny, extra
    BLAS threads only spin, and a pool of runs would oversubscribe the cores (measured: a
    2-process pool ran 5× slower with the default threads on a 2-core machine).
    """
    with threadpool_limits(limits=1, user_api="blas"):
        if engine.available(setup):
            return engine.simulate_compiled(setup, theta0, partial(_finish, setup))
        if setup.scenario.sim.engine == "compiled":
            raise ConfigError(
                "sim.engine = 'compiled' needs numba and a paper plant (plant.kind = 'paper')"
            )
        return _simulate(setup, theta0)


def _simulate(setup: Setup, theta0: Array) -> RunResult:
    sc, net = setup.scenario, setup.net
    st = LoopState(
        np.array(theta0, dtype=float),
        initial_gain(net.rho, sc.gain.gamma0),
        HistoryStack(net.n_in, net.n_out, net.rho, sc.stack.window, sc.stack.refresh,
                     sc.stack.t_delta),
    )  # fmt: skip
    setup.plant.reset(np.array(sc.initial.q), np.array(sc.initial.qd))
    s = _allocate(setup)
    reason, interrupted, k_done = None, False, 0
    wall0 = time.perf_counter()
    try:
        for k in range(setup.steps):
            t_step = time.perf_counter()
            tau = _control_step(setup, st, k, s)
            k_done = k + 1
            reason = _advance_plant(setup, tau, st.theta)
            s["step_wall"][k] = time.perf_counter() - t_step
            if reason:
                break
    except KeyboardInterrupt:
        interrupted = True
    wall = time.perf_counter() - wall0
    return _finish(setup, s, k_done, st.theta, st.saturated, reason, interrupted, wall)


def _control_step(setup: Setup, st: LoopState, k: int, s: dict[str, Array]) -> Array:
    """Measure, control, observe, record, adapt; return the motor torque to hold."""
    sc, net, plant, g = setup.scenario, setup.net, setup.plant, setup.scenario.gains
    t = k * sc.sim.control_dt
    q, qd = plant.state()
    X = np.concatenate([q, qd])
    x_d, xdot_d, xdd_d = setup.reference(t)
    e, edot, r = tracking_errors(q, qd, x_d, xdot_d, g.alpha1)
    snap = st.stack.snapshot
    reeval = setup.gamma1 != 0.0 and sc.stack.reevaluate and len(st.stack) > 0
    phi_b, jac_b = net.forward_jacobian(np.vstack([X[None], snap["X"]]) if reeval else X[None],
                                        st.theta)  # fmt: skip
    u_cmd = control_law(xdd_d, phi_b[0], r, e, edot, g.k1, g.alpha1)
    tau, u, sat = plant.torque(u_cmd)
    st.saturated += sat
    if st.obs is None:
        r_hat0 = r if sc.observer.r_hat0 == "r0" else np.zeros_like(r)
        st.obs = observer_init(r, r_hat0, u, np.full_like(r, sc.observer.delta0))
    r_tilde, delta_hat = observer_output(st.obs, r, u, setup.observer)
    f_true = setup.truth(X[None])[0]
    qacc = plant.qacc(tau)
    _record(s, k, t=t, q=q, qd=qd, x_d=x_d, e=e, u=u, tau=tau, f=f_true, f_hat=phi_b[0],
            delta_hat=delta_hat, r_tilde=r_tilde, delta_tilde=f_true + u - delta_hat,
            truth_residual=float(np.max(np.abs(qacc - (f_true + u)))),
            f_off_err=offtraj_error(setup.f_ot, net.forward(setup.X_ot, st.theta)))  # fmt: skip
    _record_state(s, k, setup, st, plant)
    phi_i, jac_i = (phi_b[1:], jac_b[1:]) if reeval else (snap["phi"], snap["jac"])
    _adapt(setup, st, t, r, jac_b[0], phi_i, jac_i, s, k)
    st.obs = observer_advance(st.obs, r_tilde, delta_hat, xdd_d, edot, setup.observer,
                              sc.sim.control_dt)  # fmt: skip
    if st.stack.accepts(t):
        st.stack.record(X, u, delta_hat, phi_b[0], None if sc.stack.reevaluate else jac_b[0])
    return tau


def _adapt(setup, st: LoopState, t, r, jac, phi_i, jac_i, s, k) -> None:
    """θ̂ and Γ⁻¹ Euler steps of the law (eqs. Implementable_Update(2), AdaptiveGamma)."""
    sc, g, net = setup.scenario, setup.scenario.gains, setup.net
    snap = st.stack.snapshot
    if setup.gamma1 != 0.0 and len(st.stack):
        resid = stack_residuals(setup.law, snap["u"], snap["delta"], phi_i, jac_i, st.theta)
        S = stack_information(jac_i)
        if _monitor_now(setup, k):
            s["stack_lambda_min"][k], s["stack_rank"][k] = fe_monitor(S, sc.metrics.rank_rtol)
        else:  # sample and hold between monitor steps
            s["stack_lambda_min"][k], s["stack_rank"][k] = (
                s["stack_lambda_min"][k - 1],
                s["stack_rank"][k - 1],
            )
    else:
        resid, S = np.zeros((0, net.n_out)), None
    direction = update_direction(jac, r, jac_i, resid, st.theta, setup.gamma1, setup.gamma2)
    st.theta = theta_step(st.theta, direction, st.gain.Gamma, g.gamma3 * dither(t),
                          sc.dither.placement, sc.projection.theta_bar, setup.eps,
                          sc.sim.control_dt)  # fmt: skip
    J = None if S is None else jac_i.reshape(-1, net.rho)
    st.gain = step_gain(st.gain, S, g.beta, setup.gamma1, sc.sim.control_dt,
                        sc.gain.lambda_min, sc.gain.lambda_max, J)  # fmt: skip


def _advance_plant(setup: Setup, tau: Array, theta: Array) -> str | None:
    """Hold τ for one control period; return a divergence reason or None."""
    if not np.all(np.isfinite(tau)):
        return engine.NONFINITE_U
    setup.plant.step(tau, setup.substeps)
    q, qd = setup.plant.state()
    return _check(setup, np.concatenate([q, qd]), theta)


def _monitor_now(setup: Setup, k: int) -> bool:
    """Eigenvalue monitors (λmin of the stack, Γ's range) run every metrics.monitor_every steps."""
    return k % setup.scenario.metrics.monitor_every == 0


def _record(s: dict[str, Array], k: int, **values) -> None:
    for key, value in values.items():
        s[key][k] = value


def _record_state(s, k: int, setup: Setup, st: LoopState, plant) -> None:
    s["theta_norm"][k] = float(np.linalg.norm(st.theta))
    s["theta_layer_norm"][k] = [np.linalg.norm(st.theta[sl]) for sl in setup.net.layer_slices()]
    s["stack_n"][k] = len(st.stack)
    if _monitor_now(setup, k):
        s["gamma_eig_min"][k], s["gamma_eig_max"][k] = eig_range(st.gain)
    else:  # sample and hold between monitor steps
        s["gamma_eig_min"][k], s["gamma_eig_max"][k] = (
            s["gamma_eig_min"][k - 1],
            s["gamma_eig_max"][k - 1],
        )
    s["body_pos"][k], s["body_quat"][k] = plant.body_poses()


def _finish(setup: Setup, s, k_done: int, theta, saturated: int, reason, interrupted, wall):
    series = {k: v[:k_done] for k, v in s.items()}
    metrics = run_metrics(series, setup.scenario.stack.t_delta, setup.f_ot)
    m = setup.scenario.metrics
    metrics.update(fe_metrics(series["t"], series["stack_lambda_min"], series["stack_rank"],
                              m.lambda_e, setup.net.rho))  # fmt: skip
    metrics.update(
        final_theta_norm=float(np.linalg.norm(theta)),
        diverged=reason is not None,
        divergence_reason=reason,
        interrupted=interrupted,
        steps=k_done,
        steps_planned=setup.steps,
        saturated_steps=saturated,
        wall_s=wall,
    )
    return RunResult(metrics, series, theta, reason is not None, reason, interrupted)

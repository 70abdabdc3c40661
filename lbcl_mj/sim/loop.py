"""The simulation loop: the controller at the control rate, MuJoCo in between (D4).

One control step k at t_k = k·dt:
  1. read X = [q; q̇]; reference x_d, ẋ_d, ẍ_d; errors e, ė, r (eqs. error, resError);
  2. one batched Φ, Φ′ at X and at every stack point (D5);
  3. u (eq. u), clipped to the motors' ctrlrange (saturation is counted and reported);
  4. observer output r̃, Δ̂ (E1);
  5. θ̂ ← Euler step of the law (proj, dither D2), Γ⁻¹ ← Euler step of eq. AdaptiveGamma,
     observer ← Euler step, then the sample (X, u, Δ̂) enters the history stack if t ≥ t_Δ;
  6. MuJoCo integrates the plant with u held for control_dt.
The math lives in pure functions elsewhere; this module only threads the state through.
A run that produces a non-finite value, leaves ‖X‖ ≤ max_state, or trips a MuJoCo divergence
warning stops there with ``diverged = True`` and the metrics of the steps it completed.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np
from threadpoolctl import threadpool_limits

from lbcl_mj.controller import control_law, tracking_errors
from lbcl_mj.history import HistoryStack
from lbcl_mj.laws import (
    dither,
    initial_gain,
    stack_information,
    stack_residuals,
    step_gain,
    theta_step,
    update_direction,
)
from lbcl_mj.metrics import offtraj_error, run_metrics
from lbcl_mj.observer import observer_advance, observer_init, observer_output
from lbcl_mj.sim.setup import Setup

Array = np.ndarray

SERIES_VECTORS = ("q", "qd", "x_d", "e", "u", "f", "f_hat", "delta_hat", "delta_tilde", "r_tilde")
SERIES_SCALARS = ("t", "f_off_err", "theta_norm", "stack_n", "gamma_eig_min", "gamma_eig_max")


@dataclass
class RunResult:
    """What one run produced: metrics, the recorded series, θ̂(T), and how it ended."""

    metrics: dict[str, float | int | bool | str | None]
    series: dict[str, Array]
    theta_final: Array
    diverged: bool = False
    reason: str | None = None


def _allocate(K: int, n: int) -> dict[str, Array]:
    out = {k: np.full((K, n), np.nan) for k in SERIES_VECTORS}
    out.update({k: np.full(K, np.nan) for k in SERIES_SCALARS})
    return out


def _check(setup: Setup, X: Array, theta: Array) -> str | None:
    """Divergence reason after a step, or None."""
    if not (np.all(np.isfinite(X)) and np.all(np.isfinite(theta))):
        return "non-finite state or weights"
    if float(np.linalg.norm(X)) > setup.scenario.sim.max_state:
        return f"‖X‖ exceeded sim.max_state = {setup.scenario.sim.max_state}"
    return setup.plant.divergence_warning()


def simulate(setup: Setup, theta0: Array) -> RunResult:
    """Run one scenario with one law from θ̂(0) = ``theta0``; never raises on divergence.

    BLAS runs single-threaded inside: the matrices are tiny (ρ × ρ, N × n × ρ), where extra
    BLAS threads only spin, and a pool of runs would oversubscribe the cores (measured: a
    2-process pool ran 5× slower with the default threads on a 2-core machine).
    """
    with threadpool_limits(limits=1, user_api="blas"):
        return _simulate(setup, theta0)


def _simulate(setup: Setup, theta0: Array) -> RunResult:
    sc, net, plant, law = setup.scenario, setup.net, setup.plant, setup.law
    g, dt = sc.gains, sc.sim.control_dt
    theta = np.array(theta0, dtype=float)
    gain = initial_gain(net.rho, sc.gain.gamma0)
    stack = HistoryStack(
        net.n_in, net.n_out, net.rho, sc.stack.window, sc.stack.refresh, sc.stack.t_delta
    )
    use_stack = setup.gamma1 != 0.0
    S_zero = np.zeros((net.rho, net.rho))
    plant.reset(np.array(sc.initial.q), np.array(sc.initial.qd))
    s = _allocate(setup.steps, net.n_out)
    obs, reason, saturated, k_done = None, None, 0, 0
    wall0 = time.perf_counter()
    for k in range(setup.steps):
        t = k * dt
        q, qd = plant.state()
        X = np.concatenate([q, qd])
        x_d, xdot_d, xdd_d = setup.reference(t)
        e, edot, r = tracking_errors(q, qd, x_d, xdot_d, g.alpha1)
        snap = stack.snapshot
        reeval = use_stack and sc.stack.reevaluate and len(stack) > 0
        Xb = np.vstack([X[None], snap["X"]]) if reeval else X[None]
        phi_b, jac_b = net.forward_jacobian(Xb, theta)
        u_cmd = control_law(xdd_d, phi_b[0], r, e, edot, g.k1, g.alpha1)
        u = np.clip(u_cmd, plant.u_min, plant.u_max)
        saturated += bool(np.any(u != u_cmd))
        if obs is None:
            r_hat0 = r if sc.observer.r_hat0 == "r0" else np.zeros_like(r)
            obs = observer_init(r, r_hat0, u, np.full_like(r, sc.observer.delta0))
        r_tilde, delta_hat = observer_output(obs, r, u, setup.observer)

        f_true = setup.truth(X[None])[0]
        _record(
            s,
            k,
            t,
            q,
            qd,
            x_d,
            e,
            u,
            f_true,
            phi_b[0],
            delta_hat,
            r_tilde,
            theta,
            gain,
            len(stack),
            offtraj_error(setup.f_ot, net.forward(setup.X_ot, theta)),
        )

        phi_i, jac_i = (phi_b[1:], jac_b[1:]) if reeval else (snap["phi"], snap["jac"])
        if use_stack and len(stack):
            resid = stack_residuals(law, snap["u"], snap["delta"], phi_i, jac_i, theta)
            S = stack_information(jac_i)
        else:
            resid, S = np.zeros((0, net.n_out)), S_zero
        tau = update_direction(jac_b[0], r, jac_i, resid, theta, setup.gamma1, setup.gamma2)
        theta = theta_step(
            theta,
            tau,
            gain.Gamma,
            g.gamma3 * dither(t),
            sc.dither.placement,
            sc.projection.theta_bar,
            setup.eps,
            dt,
        )
        gain = step_gain(gain, S, g.beta, setup.gamma1, dt, sc.gain.lambda_min, sc.gain.lambda_max)
        obs = observer_advance(obs, r_tilde, delta_hat, xdd_d, edot, setup.observer, dt)
        if stack.accepts(t):
            stack.record(X, u, delta_hat, phi_b[0], None if sc.stack.reevaluate else jac_b[0])
        k_done = k + 1
        if not np.all(np.isfinite(u)):
            reason = "non-finite control input"
            break
        plant.step(u, setup.substeps)
        q, qd = plant.state()
        reason = _check(setup, np.concatenate([q, qd]), theta)
        if reason:
            break
    wall = time.perf_counter() - wall0
    return _finish(setup, s, k_done, theta, reason, saturated, wall)


def _record(s, k, t, q, qd, x_d, e, u, f, f_hat, delta_hat, r_tilde, theta, gain, n_stack, ot):
    s["t"][k] = t
    s["q"][k], s["qd"][k], s["x_d"][k], s["e"][k], s["u"][k] = q, qd, x_d, e, u
    s["f"][k], s["f_hat"][k] = f, f_hat
    s["delta_hat"][k], s["r_tilde"][k] = delta_hat, r_tilde
    s["delta_tilde"][k] = f + u - delta_hat  # ẍ(t_k⁺) = f(X_k) + u_k on this plant
    s["theta_norm"][k] = float(np.linalg.norm(theta))
    s["stack_n"][k] = n_stack
    s["gamma_eig_min"][k], s["gamma_eig_max"][k] = gain.eig_min, gain.eig_max
    s["f_off_err"][k] = ot


def _finish(setup: Setup, s, k_done: int, theta: Array, reason, saturated: int, wall: float):
    series = {k: v[:k_done] for k, v in s.items()}
    metrics = run_metrics(series, setup.scenario.stack.t_delta, setup.f_ot)
    metrics.update(
        final_theta_norm=float(np.linalg.norm(theta)),
        diverged=reason is not None,
        divergence_reason=reason,
        steps=k_done,
        steps_planned=setup.steps,
        saturated_steps=saturated,
        wall_s=wall,
    )
    return RunResult(metrics, series, theta, reason is not None, reason)

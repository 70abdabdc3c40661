"""The control step at t_k = k·dt — written once, compiled by numba (interpreted under
``LBCL_MJ_NO_JIT=1``), run for every plant by :mod:`lbcl_mj.sim.loop`.

  0. (k > 0) the divergence check of what the physics step before left (divergence_code);
  1. read the true X = [q; q̇] from MuJoCo and the controller's X̂ = measure(X) (sim/measure.py;
     X̂ = X unless ``[sensing]`` says otherwise); reference x_d, ẋ_d, ẍ_d; errors e, ė, r of
     X̂ (eqs. error, resError);
  2. Φ, Φ′ at X and, re-evaluated with the current θ̂ (D5), at every stack point;
  3. u (eq. u) and the input map τ = M(q)·u, clipped to the motors (plant/input_map.py);
  4. observer output r̃, Δ̂ (E1); the step's record (stack/layout.py: true and measured state apart);
  5. θ̂ ← Euler step of the law (proj, dither D2), Γ⁻¹ ← Euler step of eq. AdaptiveGamma,
     observer ← Euler step; the sample (X̂, u, Δ̂) enters the history stack once t ≥ t_Δ
     (with ``stack.acceleration = "exact"``, an oracle: step k − 1's (X̂, u) with MuJoCo's q̈
     of its physics step);
  6. τ to the motors (ctrl) as the drive applies it (sim/actuate.py; by default the command)
     and the events' disturbance torque (sim/events.py; by default none), held by the loop for
     control_dt (ZOH, D4).
Every equation is a function of its home module; this module only threads the state through.

Scaling (``network.output_scaling``, Φ = s ⊙ Φ̃): the controller uses Φ in physical units, the
laws work on the problem divided by the f-scale s — the raw network's Φ̃′ (= diag(1/s)Φ′), r/s
and the stack residuals (u_i − Δ̂_i)/s + Φ̃(X_i) — so the paper's gains keep the meaning they
have for an f of order 1 (otherwise every adaptation gain would grow by s²). s = 1 (the
default, and the paper) changes nothing, bit for bit.
Nothing here scores: the truth (f, MuJoCo's q̈, the off-trajectory points) is evaluated after
the loop on what the record holds (:mod:`lbcl_mj.scoring.truth`).

State is a few arrays changed in place (:class:`LoopState`, the history :class:`Stack`); the
record is preallocated (:class:`Record`, columns named in ``stack/layout.py``), as is the
stack's sample row (``stack/layout.py``). Sample-and-hold monitors (λmin and rank of the
stack, Γ's spectrum) run every ``monitor_every`` steps.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from lbcl_mj._jit import entry, jit
from lbcl_mj.control.controller import control_law, tracking_errors
from lbcl_mj.control.observer import (
    DELTA0,
    INTEGRAL,
    R_HAT,
    R_TILDE0,
    U0,
    advance_form,
    observer_start,
    output_form,
)
from lbcl_mj.control.reference import sines
from lbcl_mj.laws.dither import dither
from lbcl_mj.laws.excitation import fe_monitor, information_and_sum, stacked
from lbcl_mj.laws.gain import gain_update, spectrum_range
from lbcl_mj.laws.update import residuals, theta_step, update_direction
from lbcl_mj.network.gram import KRONECKER_MIN, kron_gram
from lbcl_mj.network.kernel import RBF_ID, activations, forward_jacobian_into
from lbcl_mj.plant.input_map import PlantIO, input_map, write_ctrl
from lbcl_mj.sim.actuate import Actuation, actuate
from lbcl_mj.sim.events import Events
from lbcl_mj.sim.measure import Sensing, measure
from lbcl_mj.stack.history import (
    DUE,
    MAXMIN,
    N_SNAP,
    Stack,
    after_t_delta,
    stack_append,
    window_snapshot,
)
from lbcl_mj.stack.layout import (
    DELTA_HAT,
    F_HAT,
    GAMMA_MAX,
    GAMMA_MIN,
    Q_MEAS,
    QD,
    QD_MEAS,
    R_TILDE,
    STACK_LAMBDA,
    STACK_N,
    STACK_RANK,
    TAU,
    TAU_APPLIED,
    TAU_EXTERNAL,
    U_APPLIED,
    X_D,
    E,
    Q,
    T,
    U,
    sample_delta,
    sample_jac,
    sample_phi,
    sample_row,
    sample_u,
    sample_x,
)

Array = np.ndarray
STARTED, SATURATED = range(2)  # LoopState.flags
OK, NONFINITE_U, NONFINITE_X, MAX_STATE, WARNING = 0, 1, 2, 3, 10  # step / divergence codes
DIVERGED = NONFINITE_X  # codes from this one on: the physics step before diverged


class StepParams(NamedTuple):
    dt: float  # control period [s]
    alpha1: float  # [1/s]
    alpha2: float  # [1/s]
    k1: float  # [1/s]
    k_delta: float  # [1/s]
    beta: float  # forgetting [1/s]
    gamma1: float  # as the law uses it (0 for the baseline)
    gamma2: float
    gamma3: float
    lam_min: float  # λ_Γ,min
    lam_max: float  # λ_Γ,max
    theta_bar: float  # radius of Θ
    eps: float  # projection boundary layer ε
    input_sign: float  # E1: +1 corrected, −1 printed
    t_delta: float  # [s]
    delta0: float  # Δ̂(t0) [rad/s²]
    r_hat0_zero: bool  # r̂(t0) = 0 instead of r(t0)
    residual: int  # the law's stack residual: index into laws.family.RESIDUALS
    reevaluate: bool  # D5
    placement: int  # dither: index into laws.dither.PLACEMENTS
    dither_shape: int  # d(t): index into laws.dither.SHAPES
    refresh: int  # stack snapshot period [samples]
    policy: int  # stack: index into history.POLICIES (window, maxmin)
    at_current_state: bool  # stack.evaluate_at = "current_state": the group's bug (diagnostic)
    exact_acc: bool  # stack.acceleration = "exact": MuJoCo's q̈ in the stack (an oracle)
    monitor_every: int  # [steps]
    rank_rtol: float
    act: int  # activation id (network/kernel.py)
    max_state: float  # ‖X‖ above which the run has diverged (sim.max_state)


class LoopState(NamedTuple):
    theta: Array  # θ̂ (ρ,)
    Gamma_inv: Array  # Γ⁻¹ (ρ, ρ)
    chol: Array  # its Cholesky factor L, L Lᵀ = Γ⁻¹ (lower triangle; laws/gain.py)
    bounds: Array  # certified bounds on Γ⁻¹'s spectrum (laws/gain.py)
    obs: Array  # observer state (5, n), rows as in control/observer.py
    flags: Array  # int64: observer started, saturated steps


class Work(NamedTuple):
    """Scratch arrays of the learning step, allocated once per run (sizes for a full stack
    of N_max = stack.window samples)."""

    S: Array  # Σ_i Φ′ᵢᵀΦ′ᵢ (ρ, ρ)
    S_ext: Array  # [S, Jt ε; ·, εᵀε] (ρ + 1, ρ + 1): the fused rank-k update's result
    gram: Array  # flat: the Kronecker Gram's work (network/gram.work_size)
    cand: Array  # a candidate Γ⁻¹ (ρ, ρ)
    test: Array  # the exact bound test's factorisation (ρ, ρ) (laws/gain.py)
    power: Array  # (2, ρ): the bound tests' power vectors, kept from step to step (gain.py)
    kernel: Array  # flat: the network kernel's work at N_max points (kernel.work_size)
    phi: Array  # flat: Φ̃ at the stack points (N_max·n)
    jt: Array  # flat: Φ̃′ᵀ at the stack points ((ρ + 1)·n·N_max: ε's row after Jt's), as stacked
    kernel_x: Array  # flat: the kernel's work at the current state (kernel.work_size, N = 1)
    phi_x: Array  # Φ̃ at the current state (1, n)
    jt_x: Array  # Φ̃′ᵀ at the current state (ρ, n, 1)
    jt_prev: Array  # … at the step before (ρ, n): the late sample's of the exact-q̈ oracle


class Record(NamedTuple):
    vec: Array  # (K, len(layout.VEC), n)
    sca: Array  # (K, len(layout.SCA))
    theta: Array  # (K, ρ): θ̂ used at each step (before its update)


@jit
def _hold(k: int, every: int) -> bool:
    """Sample-and-hold monitors: compute at multiples of ``every``, else keep the last value."""
    return k % every != 0


@jit
def _kernel_evaluates_stack(p: StepParams) -> bool:
    """The stack's Φ̃, Φ̃′ come from the kernel at θ̂ now (D5), which leaves its factors in
    ``work.kernel`` (:func:`stack_points`' own branch; :func:`stack_products` reads them)."""
    return p.reevaluate and not p.at_current_state


@jit
def stack_points(
    p: StepParams,
    net,
    theta: Array,
    stack: Stack,
    n: int,
    phi_x: Array,
    jt_x: Array,
    work: Work,
):
    """(u_i, Δ̂_i, Φ̃(X_i), Jt) of the snapshot — Jt (ρ, n·N) the Φ̃′(X_i)ᵀ side by side
    (``excitation.stacked``) — re-evaluated at θ̂ under D5, into ``work``; or, with
    ``stack.evaluate_at = "current_state"`` (a diagnostic of the group's code's bug, never a
    default), every point's Φ̃, Φ̃′ taken at the current state: ``phi_x`` (1, n), ``jt_x``
    (ρ, n)."""
    rows = stack.snap[: stack.counters[N_SNAP]]
    N, rho = rows.shape[0], theta.shape[0]
    if p.gamma1 == 0.0 or N == 0:  # the stack term is off: nothing to evaluate
        none = np.zeros((0, n))
        return none, none, none, np.zeros((rho, 0))
    ui, di = sample_u(rows, n), sample_delta(rows, n)  # views
    if p.at_current_state:
        phi_i, jt = np.empty((N, n)), np.empty((rho, n, N))
        for i in range(N):
            phi_i[i], jt[:, :, i] = phi_x[0], jt_x
        return ui, di, phi_i, jt.reshape((rho, n * N))
    if _kernel_evaluates_stack(p):
        phi_i = work.phi[: N * n].reshape((N, n))
        jt = work.jt[: rho * n * N].reshape((rho, n, N))
        forward_jacobian_into(sample_x(rows, n), theta, net, p.act, True, work.kernel, phi_i, jt)
        return ui, di, phi_i, jt.reshape((rho, n * N))
    return ui, di, sample_phi(rows, n), stacked(sample_jac(rows, n, rho))


@jit
def stack_products(p: StepParams, net, Jt: Array, resid: Array, N: int, work: Work) -> Array:
    """S = Σ_i Φ̃′ᵢᵀΦ̃′ᵢ into ``work.S``, and Σ_i Φ̃′ᵢᵀ εᵢ (ρ,) returned, for Jt (ρ, n·N) and
    ε (n, N) in its column order: by the layers' Kronecker structure (network/gram.py) and one
    product when the kernel has just evaluated the stack's N points at θ̂ (D5), ρ ≥
    KRONECKER_MIN and the model is the DNN; else both from one rank-k update of [Jt; εᵀ]
    (excitation.information_and_sum), Jt's rows followed by ε's in ``work.jt``."""
    rho, m = Jt.shape
    if _kernel_evaluates_stack(p) and rho >= KRONECKER_MIN and p.act != RBF_ID:
        A = activations(net, N, work.kernel)
        kron_gram(net, A, Jt.reshape((rho, m // N, N)), work.gram, work.S)
        return Jt @ resid.reshape(m)
    G = work.jt[: (rho + 1) * m].reshape((rho + 1, m))
    if not _kernel_evaluates_stack(p):  # Jt was gathered elsewhere (D5 off, diagnostic)
        G[:rho] = Jt
    G[rho] = resid.reshape(m)
    g = np.empty(rho)
    information_and_sum(G, work.S_ext, work.S, g)
    return g


@jit
def _monitor_gain(k: int, p: StepParams, st: LoopState, work: Work, rec: Record) -> None:
    if _hold(k, p.monitor_every):
        rec.sca[k, GAMMA_MIN : GAMMA_MAX + 1] = rec.sca[k - 1, GAMMA_MIN : GAMMA_MAX + 1]
    else:
        rec.sca[k, GAMMA_MIN], rec.sca[k, GAMMA_MAX] = spectrum_range(st.Gamma_inv, st.bounds)


@jit
def _monitor_stack(k: int, p: StepParams, work: Work, rec: Record) -> None:
    if _hold(k, p.monitor_every):
        rec.sca[k, STACK_LAMBDA : STACK_RANK + 1] = rec.sca[k - 1, STACK_LAMBDA : STACK_RANK + 1]
    else:
        rec.sca[k, STACK_LAMBDA], rec.sca[k, STACK_RANK] = fe_monitor(work.S, p.rank_rtol)


@jit
def _adapt(k, t, p: StepParams, net, scale, r, jt_x, phi_i, Jt, u_i, d_i, st: LoopState, work, rec):
    """θ̂ and Γ⁻¹ Euler steps (eqs. Implementable_Update(2), AdaptiveGamma), in place; the
    θ̂ step uses Γ before this step's update (its factor ``st.chol``); ``jt_x`` = Φ̃′ᵀ at
    X (ρ, n), ``Jt`` the stack's (ρ, n·N); r already divided by the f-scale, u_i and Δ̂_i
    divided by it in the residuals."""
    stacked_term = Jt.shape[1] > 0
    if stacked_term:
        resid = residuals(u_i, d_i, scale, phi_i, Jt, st.theta, p.residual)
        stack_sum = stack_products(p, net, Jt, resid, phi_i.shape[0], work)
        _monitor_stack(k, p, work, rec)
    else:
        stack_sum = np.zeros(0)
    direction = update_direction(jt_x, r, stack_sum, st.theta, p.gamma1, p.gamma2)
    d = p.gamma3 * dither(t, p.dither_shape)
    new_theta = theta_step(st.theta, direction, st.chol, d, p.placement, p.theta_bar, p.eps, p.dt)
    gamma1 = p.gamma1 if stacked_term else 0.0  # no stack yet: forgetting alone
    gain_update(
        st.Gamma_inv, st.chol, st.bounds, work.S, p.beta, gamma1, p.dt, p.lam_min, p.lam_max,
        work.cand, work.test, work.power,
    )  # fmt: skip
    st.theta[:] = new_theta


@jit
def _observe(p: StepParams, st: LoopState, r: Array, u: Array):
    """(r̃, Δ̂) now; the observer starts at the first step (observer.observer_start)."""
    obs = st.obs
    if not st.flags[STARTED]:
        obs[:, :] = observer_start(r, u, p.r_hat0_zero, p.delta0)
        st.flags[STARTED] = 1
    return output_form(
        r,
        u,
        obs[R_HAT],
        obs[INTEGRAL],
        obs[R_TILDE0],
        obs[U0],
        obs[DELTA0],
        p.k_delta,
        p.alpha2,
        p.input_sign,
    )


@jit
def _record_sample(p: StepParams, stack: Stack, row: Array) -> None:
    """The sample into the window; at a refresh, the window policy's snapshot here, or the
    maxmin policy's marked due: the loop runs it (maxmin.maxmin_refresh, compiled on its own
    and only for a scenario that uses it — inlined, it lengthened every first compile)."""
    if stack_append(stack, row, p.refresh):
        if p.policy == MAXMIN:
            stack.counters[DUE] = 1
        else:
            window_snapshot(stack)


class StepArgs(NamedTuple):
    """What the control step reads and writes but k — passed as one object, ``_jit.bundle``
    of it (its arrays unboxed once per run, not once per step)."""

    p: StepParams
    net: tuple  # the raw network's kernel arguments (Φ̃; network/dnn.py)
    scale: Array  # s, per joint (n,)
    ref: tuple  # the reference's arrays (control/reference.py)
    io: PlantIO
    sensing: Sensing
    actuation: Actuation
    events: Events
    st: LoopState
    stack: Stack
    work: Work
    rec: Record
    qacc: Array  # MuJoCo's q̈ per control step (K, n), written by the loop after each physics


@entry
def control_step(k, a: StepArgs) -> int:
    """One control step (module docstring); OK, or NONFINITE_U when τ is not finite — or,
    before anything else, the divergence code of the physics step before (k > 0; then
    nothing of step k is done or recorded)."""
    p, net, scale, ref, io, st, stack, work, rec = (
        a.p, a.net, a.scale, a.ref, a.io, a.st, a.stack, a.work, a.rec
    )  # fmt: skip
    sensing, actuation, events = a.sensing, a.actuation, a.events
    X_true = np.concatenate((io.qpos, io.qvel))
    if k > 0:
        code = divergence_code(X_true, st.theta, p.max_state, io.warnings, io.watched)
        if code != OK:
            return code
    n, t = io.qpos.shape[0], k * p.dt
    X = measure(k, X_true, sensing)  # what the controller knows
    q, qd = X[:n], X[n:]
    x_d, xdot_d, xdd_d = sines(t, ref[0], ref[1], ref[2], ref[3])
    e, edot, r = tracking_errors(q, qd, x_d, xdot_d, p.alpha1)
    phi_x, rho = work.phi_x, st.theta.shape[0]
    forward_jacobian_into(
        X.reshape(1, 2 * n), st.theta, net, p.act, True, work.kernel_x, phi_x, work.jt_x
    )
    jt_x = work.jt_x.reshape((rho, n))  # Φ̃′ᵀ at X
    f_hat = scale * phi_x[0]  # Φ = s ⊙ Φ̃ [rad/s²]
    u_i, d_i, phi_i, Jt = stack_points(p, net, st.theta, stack, n, phi_x, jt_x, work)
    tau, u, saturated = input_map(
        io.M, control_law(xdd_d, f_hat, r, e, edot, p.k1, p.alpha1), io.tau_min, io.tau_max
    )
    st.flags[SATURATED] += saturated
    r_tilde, delta_hat = _observe(p, st, r, u)
    v = rec.vec[k]
    v[Q], v[QD], v[Q_MEAS], v[QD_MEAS] = X_true[:n], X_true[n:], q, qd
    v[X_D], v[E], v[U], v[TAU], v[F_HAT] = x_d, e, u, tau, f_hat
    v[DELTA_HAT], v[R_TILDE] = delta_hat, r_tilde
    rec.sca[k, T], rec.sca[k, STACK_N], rec.theta[k] = t, stack.counters[N_SNAP], st.theta
    _monitor_gain(k, p, st, work, rec)
    _adapt(k, t, p, net, scale, r / scale, jt_x, phi_i, Jt, u_i, d_i, st, work, rec)
    st.obs[R_HAT], st.obs[INTEGRAL] = advance_form(
        st.obs[R_HAT], st.obs[INTEGRAL], r_tilde, delta_hat, xdd_d, edot, p.alpha1, p.alpha2, p.dt
    )
    if p.exact_acc:  # the oracle: step k − 1's sample, with the q̈ its physics step had
        if k > 0 and after_t_delta(t - p.dt, p.t_delta):
            prev = rec.vec[k - 1]
            X_prev = np.concatenate((prev[Q_MEAS], prev[QD_MEAS]))
            jac = work.jt_prev.T  # Φ̃′ of that step (kept only for a stack that stores it)
            row = sample_row(X_prev, prev[U], a.qacc[k - 1], phi_x[0], jac, p.reevaluate)
            _record_sample(p, stack, row)
        if not p.reevaluate:
            work.jt_prev[:, :] = jt_x
    elif after_t_delta(t, p.t_delta):
        _record_sample(p, stack, sample_row(X, u, delta_hat, phi_x[0], jt_x.T, p.reevaluate))
    if not np.all(np.isfinite(tau)):
        return NONFINITE_U
    applied = actuate(k, tau, X_true[:n], actuation, io.tau_min, io.tau_max)  # the motors'
    if events.active:
        io.external[:] = events.torque[k]  # the disturbance, beside the motors (sim/events.py)
    v[TAU_APPLIED], v[TAU_EXTERNAL] = applied, io.external
    if actuation.active or events.active:
        v[U_APPLIED] = np.linalg.solve(io.M, applied + io.external)
    else:
        v[U_APPLIED] = u
    write_ctrl(io.ctrl, applied, io.act_joint, io.gear)
    return OK


@entry
def divergence_code(X, theta, max_state: float, warnings: Array, watched: Array) -> int:
    """After the physics, at its state X = [q; q̇]: NONFINITE_X, MAX_STATE, WARNING + i for
    MuJoCo warning watched[i] (MuJoCo resets the state on those), else OK. The control step
    calls it first (on what the step before left); the loop once more after the last step."""
    if not (np.all(np.isfinite(X)) and np.all(np.isfinite(theta))):
        return NONFINITE_X
    if np.linalg.norm(X) > max_state:
        return MAX_STATE
    for i in range(watched.shape[0]):
        if warnings[watched[i]] > 0:
            return WARNING + i
    return OK

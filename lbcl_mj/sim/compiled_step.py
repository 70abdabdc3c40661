"""The control step of :mod:`lbcl_mj.sim.loop`, compiled: the kernels of the compiled loop.

Each function mirrors one function of ``loop.py`` (named in its docstring) and calls the very
functions of the home modules (controller, observer, laws, gain, projection, network kernel,
drift, metrics), compiled by numba. State lives in arrays changed in place; the records are
written into preallocated series. :mod:`lbcl_mj.sim.engine` builds the inputs and drives it.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from lbcl_mj._jit import ENABLED, jit
from lbcl_mj.controller import control_law, tracking_errors
from lbcl_mj.identify.fe import fe_monitor
from lbcl_mj.laws.dither import dither
from lbcl_mj.laws.gain import gain_update, spectrum_range
from lbcl_mj.laws.update import residuals, stack_information, theta_step, update_direction
from lbcl_mj.metrics import offtraj_error
from lbcl_mj.network.kernel import forward_jacobian_kernel
from lbcl_mj.observer import advance_form, output_form
from lbcl_mj.plant.paper_dynamics import drift_by_id
from lbcl_mj.plant.pointers import call_mj, f64_at, i32_at
from lbcl_mj.reference import sines

VEC = ("q", "qd", "x_d", "e", "u", "tau", "f", "f_hat", "delta_hat", "delta_tilde", "r_tilde")
SCA = ("t", "f_off_err", "theta_norm", "stack_n", "stack_lambda_min", "gamma_eig_min",
       "gamma_eig_max", "truth_residual", "stack_rank")  # fmt: skip
C_K, C_NSNAP, C_COUNT, C_NEXT, C_SINCE, C_SAT, C_OBS, C_JAC = range(8)  # counters


class Params(NamedTuple):
    dt: float
    alpha1: float
    alpha2: float
    k1: float
    k_delta: float
    beta: float
    gamma1: float
    gamma2: float
    gamma3: float
    lam_min: float
    lam_max: float
    theta_bar: float
    eps: float
    input_sign: float
    max_state: float
    t_delta: float
    delta0: float
    linearized: bool
    reevaluate: bool
    placement: str
    substeps: int
    refresh: int
    monitor_every: int
    rank_rtol: float
    r_hat0_zero: bool
    drift: int
    act: int


if ENABLED:
    from numba import carray


class Ptrs(NamedTuple):
    """Addresses in one MjData, and of MuJoCo's mj_step / mj_forward."""

    m: int
    d: int
    qpos: int
    qvel: int
    ctrl: int
    qacc: int
    xpos: int
    xquat: int
    warn: np.ndarray  # addresses of the divergence warnings' counters (int32)
    step_fn: int
    forward_fn: int
    nbody: int


class Stack(NamedTuple):
    """History-stack ring buffer (b*) and the snapshot the laws read (s*), as in HistoryStack."""

    bx: np.ndarray
    bu: np.ndarray
    bd: np.ndarray
    bphi: np.ndarray
    bjac: np.ndarray
    sx: np.ndarray
    su: np.ndarray
    sd: np.ndarray
    sphi: np.ndarray
    sjac: np.ndarray


class Series(NamedTuple):
    vec: np.ndarray  # (K, len(VEC), n)
    sca: np.ndarray  # (K, len(SCA))
    layer: np.ndarray  # (K, layers)
    bpos: np.ndarray  # (K, nbody, 3)
    bquat: np.ndarray  # (K, nbody, 4)


@jit
def _read(addr: int, n: int):
    return carray(f64_at(addr), (n,)).copy()


@jit
def _stack_record(st, c, X, u, delta, phi, jac, keep_jac, refresh):
    """HistoryStack.record: write the ring buffer, refresh the snapshot every ``refresh``."""
    W = st.bx.shape[0]
    i = c[C_NEXT]
    st.bx[i], st.bu[i], st.bd[i], st.bphi[i] = X, u, delta, phi
    if keep_jac:
        st.bjac[i] = jac
        c[C_JAC] = 1
    c[C_NEXT] = (i + 1) % W
    c[C_COUNT] = min(c[C_COUNT] + 1, W)
    c[C_SINCE] += 1
    if c[C_SINCE] < refresh:
        return
    c[C_SINCE] = 0
    n = c[C_COUNT]
    for j in range(n):  # oldest first
        o = (c[C_NEXT] - n + j) % W
        st.sx[j], st.su[j], st.sd[j], st.sphi[j] = st.bx[o], st.bu[o], st.bd[o], st.bphi[o]
        if c[C_JAC]:
            st.sjac[j] = st.bjac[o]
    c[C_NSNAP] = n


@jit
def _record_state(k, P, theta, Gamma_inv, bounds, layer_offs, ptrs, ns, out):
    """loop._record_state: ‖θ̂‖ (total, per layer), N, Γ's eigenvalue range, body poses."""
    out.sca[k, 2] = np.linalg.norm(theta)
    for j in range(len(layer_offs) - 1):
        out.layer[k, j] = np.linalg.norm(theta[layer_offs[j] : layer_offs[j + 1]])
    out.sca[k, 3] = ns
    if k % P.monitor_every == 0:
        out.sca[k, 5], out.sca[k, 6] = spectrum_range(Gamma_inv, bounds)
    else:
        out.sca[k, 5], out.sca[k, 6] = out.sca[k - 1, 5], out.sca[k - 1, 6]
    nb = ptrs.nbody
    out.bpos[k] = carray(f64_at(ptrs.xpos), (nb, 3))
    out.bquat[k] = carray(f64_at(ptrs.xquat), (nb, 4))


@jit
def _adapt(k, t, P, r, jac0, phi_i, jac_i, su, sd, theta, Gamma, Gamma_inv, bounds, out):
    """loop._adapt: θ̂ and Γ⁻¹ steps (eqs. Implementable_Update(2), AdaptiveGamma), in place."""
    rho, n = theta.shape[0], r.shape[0]
    if P.gamma1 != 0.0 and su.shape[0] > 0:
        resid = residuals(su, sd, phi_i, jac_i, theta, P.linearized)
        S = stack_information(jac_i)
        if k % P.monitor_every == 0:
            out.sca[k, 4], out.sca[k, 8] = fe_monitor(S, P.rank_rtol)
        else:
            out.sca[k, 4], out.sca[k, 8] = out.sca[k - 1, 4], out.sca[k - 1, 8]
        J = jac_i.reshape(jac_i.shape[0] * n, rho)
    else:
        resid, S, J = np.zeros((0, n)), np.zeros((rho, rho)), np.zeros((0, rho))
    direction = update_direction(jac0, r, jac_i, resid, theta, P.gamma1, P.gamma2)
    new_theta = theta_step(theta, direction, Gamma, P.gamma3 * dither(t), P.placement,
                           P.theta_bar, P.eps, P.dt)  # fmt: skip
    G, G_inv, b, accepted = gain_update(Gamma, Gamma_inv, bounds, S, J, P.beta, P.gamma1,
                                        P.dt, P.lam_min, P.lam_max)  # fmt: skip
    if accepted:
        Gamma[:, :], Gamma_inv[:, :], bounds[:] = G, G_inv, b
    theta[:] = new_theta


@jit
def _control(k, P, net, ref, ptrs, lim, ot, theta, Gamma, Gamma_inv, bounds, obs, st, c, out):
    """loop._control_step: measure, control, observe, record, adapt; return τ."""
    rows, cols, offs = net
    n = lim.shape[1]
    t = k * P.dt
    q, qd = _read(ptrs.qpos, n), _read(ptrs.qvel, n)
    X = np.concatenate((q, qd))
    x_d, xdot_d, xdd_d = sines(t, ref[0], ref[1], ref[2], ref[3])
    e, edot, r = tracking_errors(q, qd, x_d, xdot_d, P.alpha1)
    ns = c[C_NSNAP]
    reeval = P.gamma1 != 0.0 and P.reevaluate and ns > 0
    phi_x, jac_x = forward_jacobian_kernel(X.reshape(1, 2 * n), theta, rows, cols, offs,
                                           P.act, True)  # fmt: skip
    if reeval:  # the stack points in their own call: Φ′ᵢ contiguous, no copy
        phi_i, jac_i = forward_jacobian_kernel(st.sx[:ns], theta, rows, cols, offs, P.act, True)
    else:
        phi_i, jac_i = st.sphi[:ns], st.sjac[: ns if c[C_JAC] else 0]
    phi0 = phi_x[0]
    u_cmd = control_law(xdd_d, phi0, r, e, edot, P.k1, P.alpha1)
    tau = np.minimum(np.maximum(u_cmd, lim[0]), lim[1])
    c[C_SAT] += np.any(tau != u_cmd)
    u = tau
    if not c[C_OBS]:
        obs[0] = r
        if P.r_hat0_zero:
            obs[0] = 0.0
        obs[1], obs[2], obs[3], obs[4] = 0.0, r - obs[0], u, P.delta0
        c[C_OBS] = 1
    r_tilde, delta_hat = output_form(r, u, obs[0], obs[1], obs[2], obs[3], obs[4],
                                     P.k_delta, P.alpha2, P.input_sign)  # fmt: skip
    f_true = np.array(drift_by_id(P.drift, X[0], X[1], X[2], X[3]))
    carray(f64_at(ptrs.ctrl), (n,))[:] = tau
    call_mj(ptrs.forward_fn, ptrs.m, ptrs.d)
    qacc = _read(ptrs.qacc, n)
    v = out.vec[k]
    v[0], v[1], v[2], v[3], v[4], v[5] = q, qd, x_d, e, u, tau
    v[6], v[7], v[8], v[9], v[10] = f_true, phi0, delta_hat, f_true + u - delta_hat, r_tilde
    out.sca[k, 0] = t
    out.sca[k, 7] = np.max(np.abs(qacc - (f_true + u)))
    phi_ot = forward_jacobian_kernel(ot[0], theta, rows, cols, offs, P.act, False)[0]
    out.sca[k, 1] = offtraj_error(ot[1], phi_ot)
    _record_state(k, P, theta, Gamma_inv, bounds, offs, ptrs, ns, out)
    _adapt(k, t, P, r, jac_x[0], phi_i, jac_i, st.su[:ns], st.sd[:ns],
           theta, Gamma, Gamma_inv, bounds, out)  # fmt: skip
    obs[0], obs[1] = advance_form(obs[0], obs[1], r_tilde, delta_hat, xdd_d, edot,
                                  P.alpha1, P.alpha2, P.dt)  # fmt: skip
    if t >= P.t_delta - 1e-9:
        _stack_record(st, c, X, u, delta_hat, phi0, jac_x[0], not P.reevaluate, P.refresh)
    return tau


@jit
def _advance(P, ptrs, tau, theta, n):
    """loop._advance_plant: hold τ for the control period; a divergence code or 0."""
    if not np.all(np.isfinite(tau)):
        return 1
    carray(f64_at(ptrs.ctrl), (n,))[:] = tau
    for _ in range(P.substeps):
        call_mj(ptrs.step_fn, ptrs.m, ptrs.d)
    X = np.concatenate((_read(ptrs.qpos, n), _read(ptrs.qvel, n)))
    if not (np.all(np.isfinite(X)) and np.all(np.isfinite(theta))):
        return 2
    if np.linalg.norm(X) > P.max_state:
        return 3
    for i in range(len(ptrs.warn)):
        if i32_at(ptrs.warn[i])[0] > 0:
            return 10 + i
    return 0


@jit
def run_steps(k0, k1, P, net, ref, ptrs, lim, ot, theta, Gamma, Gamma_inv, bounds, obs, st, c, out):
    """Control steps k0 … k1−1; stops at the first divergence and returns its code (else 0)."""
    for k in range(k0, k1):
        tau = _control(k, P, net, ref, ptrs, lim, ot, theta, Gamma, Gamma_inv, bounds, obs,
                       st, c, out)  # fmt: skip
        c[C_K] = k + 1
        status = _advance(P, ptrs, tau, theta, lim.shape[1])
        if status:
            return status
    return 0

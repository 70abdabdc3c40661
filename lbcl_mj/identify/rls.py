"""A rigid-body comparator: recursive least squares on the arm's joint-torque regressor.

What a user who knows the structure would pick instead of a DNN. The motor torque is linear in
the parameters p = [π; a; D; (K); (F_c)]:
    τ = Y(q, q̇, q̈) π + diag(q̈) a + diag(q̇) D + diag(q − q_s) K + diag(tanh(q̇ / v_s)) F_c,
with Y Pinocchio's joint-torque regressor (π: 10 inertial parameters per body), a the rotor
armature, D the viscous damping and F_c the smooth Coulomb levels (v_s, the friction law's
velocity scale, is taken as known from the model: the structure, not the values). Only the
base parameters are identifiable; RLS copes (its covariance stays large along unexcited
directions) and the comparison is on predictions, never on raw parameters.

Prediction: τ is affine in q̈, τ = M̂(q) q̈ + b̂(q, q̇) with b̂ = W(q, q̇, 0) p̂ and
M̂ e_j = W(q, 0, e_j) p̂ − W(q, 0, 0) p̂; the learned drift is f̂ = −M̂⁻¹ b̂ (f̂ = 0 while M̂ is
not positive definite, i.e. before enough data). Fed in closed loop the same data as the DNN
laws — (q, q̇, τ) measured and the observer's Δ̂ for q̈, from t_Δ on — and scored as they are (D6).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

Array = np.ndarray


@dataclass(frozen=True)
class RlsState:
    p: Array  # parameter estimate
    P: Array  # covariance


def regressor(truth, q: Array, v: Array, a: Array) -> Array:
    """W(q, q̇, q̈) of shape (n, 10·n_bodies + 2n (+ n springs) (+ n Coulomb)): the spring
    columns diag(q − q_s) when the model has springs, the Coulomb ones when it has friction."""
    Y = pin.computeJointTorqueRegressor(truth.model, truth.data, q, v, a)
    cols = [Y, np.diag(a), np.diag(v)]
    if np.any(truth.stiffness):
        cols.append(np.diag(q - truth.spring_origin))
    if truth.friction is not None:
        cols.append(np.diag(np.tanh(v / truth.friction.v_s)))
    return np.hstack(cols)


def true_parameters(truth) -> Array:
    """p of the model itself (for tests): inertias, armature, damping, springs, Coulomb."""
    m = truth.model
    pi = np.concatenate([m.inertias[i].toDynamicParameters() for i in range(1, m.njoints)])
    parts = [pi, m.armature, truth.damping]
    if np.any(truth.stiffness):
        parts.append(truth.stiffness)
    if truth.friction is not None:
        parts.append(np.asarray(truth.friction.F_c))
    return np.concatenate(parts)


def rls_init(n_params: int, p0: float = 1e3) -> RlsState:
    """p̂ = 0, P = p0·I."""
    return RlsState(np.zeros(n_params), p0 * np.eye(n_params))


def rls_update(st: RlsState, W: Array, tau: Array, forget: float = 1.0) -> RlsState:
    """One RLS step with forgetting factor ``forget`` ∈ (0, 1] on the sample (W, τ)."""
    PWt = st.P @ W.T
    K = np.linalg.solve(forget * np.eye(len(tau)) + W @ PWt, PWt.T).T
    p = st.p + K @ (tau - W @ st.p)
    P = (st.P - K @ PWt.T) / forget
    return RlsState(p, 0.5 * (P + P.T))


def predict_f(truth, p: Array, q: Array, v: Array) -> Array:
    """f̂(q, q̇) = −M̂(q)⁻¹ b̂(q, q̇); zero while M̂ is not positive definite."""
    n, zero = len(q), np.zeros(len(q))
    b = regressor(truth, q, v, zero) @ p
    g = regressor(truth, q, zero, zero) @ p
    M = np.column_stack([regressor(truth, q, zero, e) @ p - g for e in np.eye(n)])
    M = 0.5 * (M + M.T)
    if np.linalg.eigvalsh(M)[0] <= 1e-9 * max(1.0, np.abs(M).max()):
        return zero
    return -np.linalg.solve(M, b)


@dataclass(frozen=True)
class Regressors:
    """The regressors a prediction needs at a set of states, from Pinocchio once:
    b̂ = W(q, q̇, 0) p and M̂ e_j = W(q, 0, e_j) p − W(q, 0, 0) p, for any estimate p."""

    W0: Array  # (K, n, P): W(q, q̇, 0)
    G: Array  # (K, n, P): W(q, 0, 0)
    We: Array  # (K, n_j, n, P): W(q, 0, e_j)


def regressors(truth, q: Array, v: Array) -> Regressors:
    """The regressors at the states (q_k, q̇_k), n + 2 Pinocchio calls each."""
    n = q.shape[1]
    zero, eye = np.zeros(n), np.eye(n)
    W0 = np.array([regressor(truth, qk, vk, zero) for qk, vk in zip(q, v, strict=True)])
    G = np.array([regressor(truth, qk, zero, zero) for qk in q])
    We = np.array([[regressor(truth, qk, zero, e) for e in eye] for qk in q])
    return Regressors(W0, G, We)


def _apply(W: Array, p: Array) -> Array:
    """W p over the leading state axis (p one estimate, or one per state), as W @ p per point."""
    return W @ p if p.ndim == 1 else np.matmul(W, p[:, :, None])[..., 0]


def predict_many(R: Regressors, p: Array) -> Array:
    """f̂ = −M̂⁻¹ b̂ at every state of ``R`` (batched :func:`predict_f`): ``p`` one estimate
    (P,) for all, or one per state (K, P); zero where M̂ is not positive definite."""
    g = _apply(R.G, p)
    M = np.stack([_apply(R.We[:, j], p) - g for j in range(R.We.shape[1])], axis=2)
    b = _apply(R.W0, p)
    M = 0.5 * (M + M.transpose(0, 2, 1))
    scale = np.maximum(1.0, np.abs(M).max(axis=(1, 2)))
    ok = np.linalg.eigvalsh(M)[:, 0] > 1e-9 * scale
    out = np.zeros_like(b)
    if ok.any():
        out[ok] = -np.linalg.solve(M[ok], b[ok][..., None])[..., 0]
    return out


def rls_comparator(
    truth,
    series: dict,
    t_delta: float,
    X_ot: Array,
    f_ot: Array,
    forget: float = 1.0,
    off_every: int = 10,
    exact: bool = False,
    traj: Regressors | None = None,
    offtraj: Regressors | None = None,
) -> dict:
    """Run RLS along a recorded run; its f̂ scored like a law (D6).

    q̈ is the observer's Δ̂ (what the laws see), or with ``exact`` the true f + u (what the
    structure could do with a perfect acceleration signal); the regressor is taken at the
    measured state (``q_meas``, ``qd_meas``: what the laws see too) and the commanded τ, the
    scoring at the true one. The off-trajectory mean is
    evaluated every ``off_every`` steps and held in between. ``traj`` / ``offtraj``: the
    regressors of the run's states and of X_OT, if already computed (they do not depend on
    the variant). The per-point definition (:func:`predict_f`, :func:`regressor` each step) is
    the reference this batched form is tested against.
    """
    q, v, tau, t = (series[k] for k in ("q", "qd", "tau", "t"))
    n = q.shape[1]
    traj = traj or regressors(truth, q, v)
    offtraj = offtraj or regressors(truth, X_ot[:, :n], X_ot[:, n:])
    acc = series["f"] + series["u"] if exact else series["delta_hat"]
    qm, vm = series.get("q_meas", q), series.get("qd_meas", v)  # what a real RLS would read
    st = rls_init(traj.W0.shape[2])
    history = np.empty((len(t), traj.W0.shape[2]))  # the estimate each step predicts with
    for k in range(len(t)):
        history[k] = st.p
        if t[k] >= t_delta - 1e-9:
            st = rls_update(st, regressor(truth, qm[k], vm[k], acc[k]), tau[k], forget)
    on = np.linalg.norm(series["f"] - predict_many(traj, history), axis=1)
    off = _offtraj_errors(offtraj, f_ot, history, off_every)
    late = t >= 0.5 * t[-1]
    rms = lambda a: float(np.sqrt(np.mean(a**2)))  # noqa: E731
    return {
        "rms_f": rms(on),
        "rms_f_offtraj": rms(off),
        "rms_f_late": rms(on[late]),
        "rms_f_offtraj_late": rms(off[late]),
        "params": st.p,
    }


def _offtraj_errors(R: Regressors, f_ot: Array, history: Array, every: int) -> Array:
    """mean_j ‖f(X_OT,j) − f̂(X_OT,j)‖ every ``every`` steps, held in between."""
    at = np.arange(0, len(history), every)
    errs = np.array(
        [np.mean(np.linalg.norm(f_ot - predict_many(R, history[k]), axis=1)) for k in at]
    )
    return np.repeat(errs, every)[: len(history)]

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


def rls_comparator(
    truth,
    series: dict,
    t_delta: float,
    X_ot: Array,
    f_ot: Array,
    forget: float = 1.0,
    off_every: int = 10,
    exact: bool = False,
) -> dict:
    """Run RLS along a recorded run; its f̂ scored like a law (D6).

    q̈ is the observer's Δ̂ (what the laws see), or with ``exact`` the true f + u (what the
    structure could do with a perfect acceleration signal). The off-trajectory mean is
    evaluated every ``off_every`` steps and held in between (Pinocchio is called per point).
    """
    q, v, tau, t = (series[k] for k in ("q", "qd", "tau", "t"))
    acc = series["f"] + series["u"] if exact else series["delta_hat"]
    st, n = rls_init(regressor(truth, q[0], v[0], acc[0]).shape[1]), q.shape[1]
    on, off = np.empty(len(t)), np.empty(len(t))
    for k in range(len(t)):
        on[k] = np.linalg.norm(series["f"][k] - predict_f(truth, st.p, q[k], v[k]))
        if k % off_every == 0:
            pred = np.array([predict_f(truth, st.p, x[:n], x[n:]) for x in X_ot])
            off[k] = np.mean(np.linalg.norm(f_ot - pred, axis=1))
        else:
            off[k] = off[k - 1]
        if t[k] >= t_delta - 1e-9:
            st = rls_update(st, regressor(truth, q[k], v[k], acc[k]), tau[k], forget)
    late = t >= 0.5 * t[-1]
    rms = lambda a: float(np.sqrt(np.mean(a**2)))  # noqa: E731
    return {"rms_f": rms(on), "rms_f_offtraj": rms(off), "rms_f_late": rms(on[late]),
            "rms_f_offtraj_late": rms(off[late]), "params": st.p}  # fmt: skip

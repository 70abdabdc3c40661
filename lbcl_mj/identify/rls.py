"""A rigid-body comparator: recursive least squares on the arm's joint-torque regressor.

What a user who knows the structure would pick instead of a DNN. The motor torque is linear in
the parameters p = [π; a; D; (K); (F_c)]:
    τ = Y(q, q̇, q̈) π + diag(q̈) a + diag(q̇) D + diag(q − q_s) K + diag(tanh(q̇ / v_s)) F_c,
with Y Pinocchio's joint-torque regressor (π: 10 inertial parameters per body), a the rotor
armature, D the viscous damping and F_c the smooth Coulomb levels (v_s, the friction law's
velocity scale, is taken as known from the model: the structure, not the values). Only the
base parameters are identifiable; RLS copes (its covariance stays large along unexcited
directions) and the comparison is on predictions, never on raw parameters.

Forgetting: the recursion forgets with factor :data:`FORGET` per sample (a memory of
1/(1 − λ) = 1000 samples, 10 s at 100 Hz), so that it can follow a plant that changes (a
payload); without it the covariance shrinks for ever and the estimate cannot move
(docs/diagnostics.md, "The rigid-body comparator", has the measured choice). A run whose f̂ is
worse than :data:`DIVERGED_FACTOR` × f̂ ≡ 0 along the run is reported as diverged.

Prediction: τ is affine in q̈, τ = M̂(q) q̈ + b̂(q, q̇) with b̂ = W(q, q̇, 0) p̂ and
M̂ e_j = W(q, 0, e_j) p̂ − W(q, 0, 0) p̂; the learned drift is f̂ = −M̂⁻¹ b̂ (f̂ = 0 while M̂ is
not positive definite, i.e. before enough data). Fed in closed loop the same data as the DNN
laws — (q, q̇, τ) measured and the observer's Δ̂ for q̈, from t_Δ on — and scored as they are (D6).
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from lbcl_mj._jit import entry

Array = np.ndarray
FORGET = 0.999  # forgetting factor per sample [-]
DIVERGED_FACTOR = 10.0  # diverged: RMS ‖f − f̂‖ above this × f̂ ≡ 0's along the run [-]


@dataclass(frozen=True)
class RlsState:
    p: Array  # parameter estimate
    P: Array  # covariance


def regressor(truth, q: Array, v: Array, a: Array) -> Array:
    """W(q, q̇, q̈) of shape (n, 10·n_bodies + 2n (+ n springs) (+ n Coulomb)): the spring
    columns diag(q − q_s) when the model has springs, the Coulomb ones when it has friction."""
    return regressor_batch(truth, q[None], v[None], a[None])[0]


def regressor_batch(truth, q: Array, v: Array, a: Array) -> Array:
    """:func:`regressor` at K states: ``q``, ``v``, ``a`` of shape (K, n) → (K, n, P). One
    Pinocchio call per state; the diagonal columns for all states together."""
    K, n = q.shape
    first = pin.computeJointTorqueRegressor(truth.model, truth.data, q[0], v[0], a[0])
    Y = np.empty((K, n, first.shape[1]))
    Y[0] = first
    for k in range(1, K):
        Y[k] = pin.computeJointTorqueRegressor(truth.model, truth.data, q[k], v[k], a[k])
    diagonal = [a, v]  # armature, damping
    if np.any(truth.stiffness):
        diagonal.append(q - truth.spring_origin)
    if truth.friction is not None:
        diagonal.append(np.tanh(v / truth.friction.v_s))
    cols = np.zeros((K, n, len(diagonal), n))
    for c, values in enumerate(diagonal):
        cols[:, np.arange(n), c, np.arange(n)] = values
    return np.concatenate([Y, cols.reshape(K, n, len(diagonal) * n)], axis=2)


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
    """One RLS step with forgetting factor ``forget`` ∈ (0, 1] on the sample (W, τ):
    :func:`rls_steps` on a copy of the state."""
    p, P = st.p.copy(), np.array(st.P, dtype=float)
    rls_steps(W[None], np.asarray(tau, dtype=float)[None], np.ones(1, np.bool_), forget, p, P)
    return RlsState(p, P)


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
    zero = np.zeros_like(q)
    W0 = regressor_batch(truth, q, v, zero)
    G = regressor_batch(truth, q, zero, zero)
    We = np.stack([regressor_batch(truth, q, zero, np.broadcast_to(e, q.shape)) for e in np.eye(n)])
    return Regressors(W0, G, We.transpose(1, 0, 2, 3))


def _apply(W: Array, p: Array) -> Array:
    """W p over the leading state axis (p one estimate, or one per state), as W @ p per point."""
    return W @ p if p.ndim == 1 else np.matmul(W, p[:, :, None])[..., 0]


def predict_many(R: Regressors, p: Array) -> Array:
    """f̂ = −M̂⁻¹ b̂ at every state of ``R`` (batched :func:`predict_f`): ``p`` one estimate
    (P,) for all, or one per state (K, P); zero where M̂ is not positive definite."""
    g = _apply(R.G, p)
    M = np.stack([_apply(R.We[:, j], p) - g for j in range(R.We.shape[1])], axis=2)
    return _drift(M, _apply(R.W0, p))


def predict_grid(R: Regressors, H: Array) -> Array:
    """f̂ of every estimate (rows of ``H``, (A, P)) at every state of ``R``: (A, K, n)."""
    g = np.tensordot(H, R.G, axes=([1], [2]))  # (A, K, n)
    M = np.tensordot(H, R.We, axes=([1], [3])).transpose(0, 1, 3, 2) - g[..., None]
    return _drift(M, np.tensordot(H, R.W0, axes=([1], [2])))


def _drift(M: Array, b: Array) -> Array:
    """−M⁻¹ b over the leading axes, M symmetrised; zero where M is not positive definite."""
    M = 0.5 * (M + np.swapaxes(M, -1, -2))
    scale = np.maximum(1.0, np.abs(M).max(axis=(-2, -1)))
    ok = np.linalg.eigvalsh(M)[..., 0] > 1e-9 * scale
    out = np.zeros_like(b)
    if ok.any():
        out[ok] = -np.linalg.solve(M[ok], b[ok][..., None])[..., 0]
    return out


@entry
def rls_steps(W: Array, tau: Array, active: Array, forget: float, p: Array, P: Array) -> Array:
    """RLS with forgetting factor ``forget`` ∈ (0, 1] along K samples, on (p̂, P) in place:
    at each ``active`` step, with the innovation covariance S = λ I + W P Wᵀ,
    K = P Wᵀ S⁻¹, p̂ ← p̂ + K (τ − W p̂), P ← (P − K W P) / λ (kept symmetric); W (K, n, P),
    τ (K, n). Returns (K, P): the estimate each step predicts with, before its own update.
    Written as loops, S solved by its Cholesky factor; a step whose S is not numerically
    positive definite (a pivot ≤ 0 or not finite: P has lost its definiteness) is skipped —
    p̂ and P stay as they were."""
    K, n, m = W.shape
    out = np.empty((K, m))
    PWt, gain, S, e = np.empty((m, n)), np.empty((m, n)), np.empty((n, n)), np.empty(n)
    for k in range(K):
        out[k] = p
        if not active[k]:
            continue
        Wk = W[k]
        for i in range(m):  # P Wᵀ
            for r in range(n):
                acc = 0.0
                for j in range(m):
                    acc += P[i, j] * Wk[r, j]
                PWt[i, r] = acc
        for r in range(n):  # S (lower triangle) and the innovation e = τ − W p̂
            for c in range(r + 1):
                acc = forget if r == c else 0.0
                for j in range(m):
                    acc += Wk[r, j] * PWt[j, c]
                S[r, c] = acc
            acc = tau[k, r]
            for j in range(m):
                acc -= Wk[r, j] * p[j]
            e[r] = acc
        definite = True
        for c in range(n):  # S ← its Cholesky factor, in place
            d = S[c, c]
            for j in range(c):
                d -= S[c, j] * S[c, j]
            if not d > 0.0 or not np.isfinite(d):
                definite = False
                break
            S[c, c] = np.sqrt(d)
            for r in range(c + 1, n):
                acc = S[r, c]
                for j in range(c):
                    acc -= S[r, j] * S[c, j]
                S[r, c] = acc / S[c, c]
        if not definite:
            continue
        for i in range(m):  # K = P Wᵀ S⁻¹: row i solves S x = (P Wᵀ)_i
            for r in range(n):
                acc = PWt[i, r]
                for j in range(r):
                    acc -= S[r, j] * gain[i, j]
                gain[i, r] = acc / S[r, r]
            for r in range(n - 1, -1, -1):
                acc = gain[i, r]
                for j in range(r + 1, n):
                    acc -= S[j, r] * gain[i, j]
                gain[i, r] = acc / S[r, r]
        for i in range(m):
            for r in range(n):
                p[i] += gain[i, r] * e[r]
        for i in range(m):  # P ← (P − K (P Wᵀ)ᵀ) / λ, symmetrised
            for j in range(i + 1):
                acc = 0.0
                for r in range(n):
                    acc += gain[i, r] * PWt[j, r] + gain[j, r] * PWt[i, r]
                value = (0.5 * (P[i, j] + P[j, i]) - 0.5 * acc) / forget
                P[i, j] = value
                P[j, i] = value
    return out


def rls_comparator(
    truth,
    series: dict,
    t_delta: float,
    X_ot: Array,
    f_ot: Array,
    forget: float = FORGET,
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
    W = regressor_batch(truth, qm, vm, acc)
    history = rls_steps(W, tau, t >= t_delta - 1e-9, forget, st.p, st.P)  # st: the final one
    on = np.linalg.norm(series["f"] - predict_many(traj, history), axis=1)
    off = _offtraj_errors(offtraj, f_ot, history, off_every)
    late = t >= 0.5 * t[-1]
    rms = lambda a: float(np.sqrt(np.mean(a**2)))  # noqa: E731
    zero = rms(np.linalg.norm(series["f"], axis=1))  # f̂ ≡ 0 along the run
    return {
        "rms_f": rms(on),
        "rms_f_offtraj": rms(off),
        "rms_f_late": rms(on[late]),
        "rms_f_offtraj_late": rms(off[late]),
        "rms_f_reference": zero,
        "forget": forget,
        "diverged": not rms(on) <= DIVERGED_FACTOR * zero,  # NaN counts as diverged
        "params": st.p,
    }


def _offtraj_errors(R: Regressors, f_ot: Array, history: Array, every: int) -> Array:
    """mean_j ‖f(X_OT,j) − f̂(X_OT,j)‖ every ``every`` steps, held in between."""
    at = np.arange(0, len(history), every)
    errs = np.concatenate(
        [
            np.linalg.norm(f_ot - predict_grid(R, history[chunk]), axis=2).mean(axis=1)
            for chunk in np.array_split(at, max(1, len(at) // 200))
        ]
    )
    return np.repeat(errs, every)[: len(history)]


def warm_up() -> float:
    """Compile (or load from numba's cache) :func:`rls_steps`; its seconds (``lbcl-mj
    compile``)."""
    t0 = time.perf_counter()
    rls_update(rls_init(2), np.ones((1, 2)), np.ones(1))
    return time.perf_counter() - t0


def rls_variants(truth, series: dict, t_delta: float, X_ot: Array, f_ot: Array) -> dict:
    """The comparator fed the observer's q̈ ("observer") and the exact one ("exact"), on the
    regressors of the run's states and of X_OT computed once."""
    n = series["q"].shape[1]
    traj = regressors(truth, series["q"], series["qd"])
    off = regressors(truth, X_ot[:, :n], X_ot[:, n:])
    return {
        kind: rls_comparator(
            truth, series, t_delta, X_ot, f_ot, exact=kind == "exact", traj=traj, offtraj=off
        )
        for kind in ("observer", "exact")
    }

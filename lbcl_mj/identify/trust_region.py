"""The oracle's least-squares solver: a scaled trust-region Gauss–Newton method on the ρ × ρ
normal equations, compiled.

Problem: min ½‖R(θ)‖², R(θ) = [(F − Φ(X, θ))/√M ; √σ θ] (eq. Loss Function on a sample of M
points), J = [−Φ′(X, θ)/√M ; √σ I].

Method: Moré (1978) — the unconstrained case of the trust-region reflective method of Branch,
Coleman & Li (1999) that ``scipy.optimize.least_squares(method="trf", x_scale="jac")`` runs,
with its tolerances, radius rules and step acceptance: variables scaled by J's column norms
(kept non-decreasing); radius Δ₀ = ‖θ₀ ⊙ col norms‖ (1 if 0), quartered when a step achieves
less than ¼ of its predicted reduction, doubled when more than ¾ with the step on the boundary;
a step is taken when it lowers the cost; the subproblem min ‖J_h p + R‖, ‖p‖ ≤ Δ solved from
J_h's singular values by Newton's method on the secular equation (≤ 10 iterations, to 1 % of Δ).
Stops when ‖JᵀR‖∞ < GTOL, when a taken step lowers the cost by less than FTOL of it (with ratio
> ¼), when it moves θ by less than XTOL (XTOL + ‖θ‖), or after ``max_nfev`` evaluations.

What differs is the linear algebra: each iteration forms JᵀJ = Φ′ᵀΦ′/M + σI as one symmetric
rank-k update of the kernel's Φ′ (``_blas.gram_update``) and takes the eigen-decomposition of
the scaled JᵀJ — J_h's squared singular values and right singular vectors; Uᵀ R enters only as
s ⊙ UᵀR = Vᵀ J_hᵀR — instead of a singular value decomposition of the tall (nM + ρ) × ρ J.
Squaring J costs digits only below √eps of its largest singular value, which σ > 0 keeps away.
JᵀJ is formed only at the steps taken. The whole iteration is one compiled function: no
interpreter between evaluations. Measured against scipy's solver on every shipped scenario in
`benchmarks/compare_oracle_solvers.py`.
"""

from __future__ import annotations

import math
import time
from typing import NamedTuple

import numpy as np

from lbcl_mj._blas import gram_update
from lbcl_mj._jit import entry, jit
from lbcl_mj.network.kernel import forward_jacobian_into, work_size

Array = np.ndarray
FTOL = XTOL = GTOL = 1e-8  # termination tolerances (scipy's least_squares defaults)
EPS = np.finfo(float).eps
MAX_NFEV, GTOL_MET, FTOL_MET, XTOL_MET, BOTH_MET = range(5)  # Solved.status


class Solved(NamedTuple):
    x: Array  # the last θ taken
    cost: float  # ½‖R(θ)‖² there
    nfev: int  # evaluations of R
    status: int  # MAX_NFEV, GTOL_MET, FTOL_MET, XTOL_MET or BOTH_MET


class Problem(NamedTuple):
    """The data of R and the kernel's work arrays (:func:`problem`)."""

    X: Array  # (M, n_in) sample points
    Ft: Array  # (n·M,) f at them, column order o·M + i (the kernel's Jt columns)
    sigma: float
    net: tuple  # DNN.kernel_args()
    act: int
    work: Array  # kernel work (M points)
    phi: Array  # (M, n)
    jt: Array  # (ρ, n, M): Φ′ᵀ at the last evaluation
    e: Array  # (n·M,): F − Φ at the last evaluation, column order


def problem(net, X: Array, F: Array, sigma: float) -> Problem:
    """The least-squares problem of the module docstring for ``net`` on (X, F)."""
    X = np.ascontiguousarray(X, dtype=float)
    M, n, rho, args = len(X), net.n_out, net.rho, net.kernel_args()
    Ft = np.ascontiguousarray(np.asarray(F, dtype=float).T).ravel()
    return Problem(
        X=X,
        Ft=Ft,
        sigma=float(sigma),
        net=args,
        act=net.act_id,
        work=np.empty(work_size(args, M)),
        phi=np.empty((M, n)),
        jt=np.empty((rho, n, M)),
        e=np.empty(n * M),
    )


@jit(inline="never")
def _cost(pb: Problem, theta: Array) -> float:
    """½‖R(θ)‖², leaving Φ′ᵀ(θ) in ``pb.jt`` and F − Φ in ``pb.e``."""
    forward_jacobian_into(pb.X, theta, pb.net, pb.act, True, pb.work, pb.phi, pb.jt)
    M, n = pb.phi.shape
    for o in range(n):
        for i in range(M):
            pb.e[o * M + i] = pb.Ft[o * M + i] - pb.phi[i, o]
    return 0.5 * (pb.e @ pb.e / M + pb.sigma * (theta @ theta))


@jit(inline="never")
def _derivatives(pb: Problem, theta: Array, A: Array) -> Array:
    """JᵀR (returned) and JᵀJ = Φ′ᵀΦ′/M + σI (into A) at the θ of the last :func:`_cost`."""
    rho, n, M = pb.jt.shape
    Jt = pb.jt.reshape((rho, n * M))
    A[:, :] = 0.0
    for a in range(rho):
        A[a, a] = pb.sigma
    gram_update(Jt, A, 1.0 / M, 1.0)
    return pb.sigma * theta - (Jt @ pb.e) / M


@jit
def _secular(s2: Array, suf: Array, alpha: float, delta: float):
    """(‖p(α)‖ − Δ, its derivative in α) for p(α) = −V (suf / (s² + α))."""
    denom = s2 + alpha
    norm = np.sqrt(np.sum((suf / denom) ** 2))
    return norm - delta, -np.sum(suf**2 / denom**3) / norm


@jit(inline="never")
def subproblem(s2: Array, Vd: Array, g_h: Array, delta: float, alpha: float, m: int):
    """argmin ‖J_h p + R‖ subject to ‖p‖ ≤ Δ, from J_h's squared singular values s2
    (descending) and right singular vectors Vd (columns in the same order), g_h = J_hᵀR and
    m = len(R) (the rank test): the Gauss–Newton step if it fits, else p(α) on the boundary
    (module docstring). Returns (p, α)."""
    suf = Vd.T @ g_h  # s ⊙ UᵀR
    full_rank = math.sqrt(s2[-1]) > EPS * m * math.sqrt(s2[0])
    if full_rank:
        p = -(Vd @ (suf / s2))
        if np.sqrt(np.sum(p * p)) <= delta:
            return p, 0.0
    upper = np.sqrt(np.sum(suf * suf)) / delta
    lower = 0.0
    if full_rank:
        f0, df0 = _secular(s2, suf, 0.0, delta)
        lower = -f0 / df0
    if alpha == 0.0 and not full_rank:
        alpha = max(0.001 * upper, math.sqrt(lower * upper))
    for _ in range(10):
        if alpha < lower or alpha > upper:
            alpha = max(0.001 * upper, math.sqrt(lower * upper))
        f, df = _secular(s2, suf, alpha, delta)
        if f < 0:
            upper = alpha
        ratio = f / df
        lower = max(lower, alpha - ratio)
        alpha -= (f + delta) * ratio / delta
        if abs(f) < 0.01 * delta:
            break
    p = -(Vd @ (suf / (s2 + alpha)))
    return p * (delta / np.sqrt(np.sum(p * p))), alpha


@jit
def _norm(x: Array) -> float:
    return math.sqrt(np.sum(x * x))


@entry
def _solve(pb: Problem, x0: Array, m: int, max_nfev: int):
    rho = x0.shape[0]
    x = x0.copy()
    A = np.empty((rho, rho))
    cost = _cost(pb, x)
    g = _derivatives(pb, x, A)
    nfev, status = 1, -1
    col = np.sqrt(np.diag(A).copy())
    for a in range(rho):
        col[a] = 1.0 if col[a] == 0.0 else col[a]
    delta = _norm(x * col)
    delta = 1.0 if delta == 0.0 else delta
    alpha = 0.0
    while True:
        if np.max(np.abs(g)) < GTOL:
            status = GTOL_MET
        if status >= 0 or nfev == max_nfev:
            break
        d = 1.0 / col
        g_h = d * g
        A_h = A * np.outer(d, d)
        w, V = np.linalg.eigh(A_h)
        s2 = np.maximum(w[::-1], 0.0)  # descending, as singular values come
        Vd = np.ascontiguousarray(V[:, ::-1])
        reduction, x_new, cost_new = -1.0, x, cost
        while reduction <= 0 and nfev < max_nfev:
            p_h, alpha = subproblem(s2, Vd, g_h, delta, alpha, m)
            predicted = -(0.5 * (p_h @ (A_h @ p_h)) + g_h @ p_h)
            step = d * p_h
            x_new = x + step
            cost_new = _cost(pb, x_new)
            nfev += 1
            p_norm = _norm(p_h)
            if not np.isfinite(cost_new):
                delta = 0.25 * p_norm
                continue
            reduction = cost - cost_new
            if predicted > 0:
                ratio = reduction / predicted
            else:
                ratio = 1.0 if predicted == reduction == 0 else 0.0
            if ratio < 0.25:
                delta_new = 0.25 * p_norm
            elif ratio > 0.75 and p_norm > 0.95 * delta:
                delta_new = 2.0 * delta
            else:
                delta_new = delta
            f_ok = reduction < FTOL * cost and ratio > 0.25
            x_ok = _norm(step) < XTOL * (XTOL + _norm(x))
            if f_ok or x_ok:
                status = BOTH_MET if f_ok and x_ok else FTOL_MET if f_ok else XTOL_MET
                break
            alpha *= delta / delta_new
            delta = delta_new
        if reduction > 0:  # pb still holds x_new's Φ′ and residual
            x, cost = x_new, cost_new
            g = _derivatives(pb, x, A)
            col = np.maximum(np.sqrt(np.diag(A).copy()), col)
    return x, cost, nfev, max(status, MAX_NFEV)


def solve(pb: Problem, x0: Array, max_nfev: int = 2000) -> Solved:
    """Minimise ½‖R(θ)‖² from ``x0`` (module docstring)."""
    m = pb.Ft.size + len(x0)
    x, cost, nfev, status = _solve(pb, np.ascontiguousarray(x0, dtype=float), m, max_nfev)
    return Solved(x=x, cost=float(cost), nfev=int(nfev), status=int(status))


def warm_up() -> float:
    """Compile (or load from numba's cache) the solver, on a tiny problem — one compile
    serves every network and sample; its seconds (``lbcl-mj compile``)."""
    from lbcl_mj.network.dnn import DNN

    net = DNN(4, [2], 2)
    X = np.linspace(-1.0, 1.0, 16).reshape(4, 4)
    t0 = time.perf_counter()
    solve(problem(net, X, np.zeros((4, 2)), 1e-6), np.full(net.rho, 0.1), 3)
    return time.perf_counter() - t0

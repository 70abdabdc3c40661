"""Compiled (numba) kernel for Φ and Φ′ over a batch: the hot path of every control step.

Same math as :class:`lbcl_mj.network.dnn.DNN`'s numpy path (the reference), point by point:
forward through the layers keeping the augmented activations φ_j, then B = ∂Φ/∂Φ_j from the
output back, writing Φ′_j = B (I ⊗ φ_jᵀ) into the column-major θ layout. A test keeps the two
paths within 1e-12. numba is optional: without it the numpy path runs.
"""

from __future__ import annotations

import math

import numpy as np

try:
    from numba import njit
except ImportError:  # pragma: no cover - exercised only where numba is absent
    njit = None

ACT_IDS = {"tanh": 0, "sigmoid": 1, "swish": 2}


def _act(y: float, act: int) -> float:
    if act == 0:
        return math.tanh(y)
    s = 0.5 * (1.0 + math.tanh(0.5 * y))
    return s if act == 1 else y * s


def _dact(y: float, a: float, act: int) -> float:
    """σ′(y), reusing a = σ(y) where it gives σ′ directly (tanh, sigmoid)."""
    if act == 0:
        return 1.0 - a * a
    if act == 1:
        return a * (1.0 - a)
    s = 0.5 * (1.0 + math.tanh(0.5 * y))
    return s + y * s * (1.0 - s)


def _forward_point(x, theta, rows, cols, offsets, act, acts, pre):
    """Fill acts[j, :rows[j]] = φ_j (φ_0 = X_a) and pre[j, :cols[j]] = Φ_j for one point."""
    L = len(rows)
    for r in range(rows[0] - 1):
        acts[0, r] = x[r]
    acts[0, rows[0] - 1] = 1.0
    for j in range(L):
        if j > 0:
            for r in range(rows[j] - 1):
                acts[j, r] = _act(pre[j - 1, r], act)
            acts[j, rows[j] - 1] = 1.0
        off, R = offsets[j], rows[j]
        for c in range(cols[j]):
            acc = 0.0
            for r in range(R):
                acc += theta[off + r + c * R] * acts[j, r]
            pre[j, c] = acc


def _fj_kernel(X, theta, rows, cols, offsets, act, want_jac):
    N, L = X.shape[0], len(rows)
    n_out = cols[L - 1]
    width = max(rows.max(), cols.max())
    phi = np.empty((N, n_out))
    jac = np.empty((N, n_out, offsets[L] if want_jac else 0))  # every entry is written
    acts = np.empty((L, width))
    pre = np.empty((L, width))
    B = np.empty((n_out, width))
    Bn = np.empty((n_out, width))
    for i in range(N):
        _forward_point(X[i], theta, rows, cols, offsets, act, acts, pre)
        for o in range(n_out):
            phi[i, o] = pre[L - 1, o]
        if not want_jac:
            continue
        B[:, :] = 0.0
        for o in range(n_out):
            B[o, o] = 1.0
        for j in range(L - 1, -1, -1):
            R, C, off = rows[j], cols[j], offsets[j]
            for o in range(n_out):
                for c in range(C):
                    b = B[o, c]
                    for r in range(R):
                        jac[i, o, off + c * R + r] = b * acts[j, r]
            if j > 0:  # B ← (B v_jᵀ[:, :w]) ⊙ σ′(Φ_{j-1}); the bias row has no derivative
                for o in range(n_out):
                    for r in range(R - 1):
                        acc = 0.0
                        for c in range(C):
                            acc += B[o, c] * theta[off + r + c * R]
                        Bn[o, r] = acc * _dact(pre[j - 1, r], acts[j, r], act)
                for o in range(n_out):
                    for r in range(R - 1):
                        B[o, r] = Bn[o, r]
    return phi, jac


if njit is not None:
    _act = njit(cache=True, inline="always")(_act)
    _dact = njit(cache=True, inline="always")(_dact)
    _forward_point = njit(cache=True)(_forward_point)
    forward_jacobian_kernel = njit(cache=True)(_fj_kernel)
else:  # pragma: no cover
    forward_jacobian_kernel = None


def available() -> bool:
    """True when the compiled kernel can run."""
    return forward_jacobian_kernel is not None

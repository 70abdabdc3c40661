"""Compiled (numba) kernel for Φ and Φ′ over a batch: the hot path of every control step.

Same math as :class:`lbcl_mj.network.dnn.DNN`'s numpy path (the reference), layer by layer
over the whole batch (the loops over the points are innermost, so they vectorise): forward
through the layers keeping the augmented activations φ_j, then B = ∂Φ/∂Φ_j from the output
back, writing Φ′_j = B (I ⊗ φ_jᵀ) into the column-major θ layout. tanh is computed from one
exp (:func:`_tanh`). A test keeps the two paths within 1e-12. Under ``LBCL_MJ_NO_JIT=1`` the
same source runs interpreted.
"""

from __future__ import annotations

import math

import numpy as np

from lbcl_mj._jit import ENABLED, jit

ACT_IDS = {"tanh": 0, "sigmoid": 1, "swish": 2}


@jit
def _tanh(y: float) -> float:
    """tanh(y) = 1 − 2/(e^{2|y|} + 1), odd: one exp instead of libm's tanh (docs/speed.md).

    Absolute error ≤ 3e-16 (relative accuracy is lost only where |tanh y| < 1e-16 matters
    nowhere downstream); NaN stays NaN.
    """
    ay = abs(y)
    if ay < 20.0:
        t = 1.0 - 2.0 / (math.exp(2.0 * ay) + 1.0)
    elif ay >= 20.0:  # tanh(20) = 1 − 8e-18 rounds to 1
        t = 1.0
    else:
        return y  # NaN
    return t if y >= 0.0 else -t


@jit
def _act(y: float, act: int) -> float:
    if act == 0:
        return _tanh(y)
    s = 0.5 * (1.0 + _tanh(0.5 * y))
    return s if act == 1 else y * s


@jit
def _dact(y: float, a: float, act: int) -> float:
    """σ′(y), reusing a = σ(y) where it gives σ′ directly (tanh, sigmoid)."""
    if act == 0:
        return 1.0 - a * a
    if act == 1:
        return a * (1.0 - a)
    s = 0.5 * (1.0 + _tanh(0.5 * y))
    return s + y * s * (1.0 - s)


@jit(inline="never")  # called from three compiled sites: compiled once (lbcl_mj/_jit.py)
def _forward(X, theta, rows, cols, offsets, center, scale, act, A, P):
    """A[j, r, i] = φ_j[r] (φ_0 = X_a, scaled; last row the bias 1), P[j, c, i] = Φ̃_j[c]."""
    N, L = X.shape[0], len(rows)
    for r in range(rows[0] - 1):
        for i in range(N):
            A[0, r, i] = (X[i, r] - center[r]) * scale[r]
    for j in range(L):
        R, off = rows[j], offsets[j]
        if j > 0:
            for r in range(R - 1):
                for i in range(N):
                    A[j, r, i] = _act(P[j - 1, r, i], act)
        A[j, R - 1, :] = 1.0
        for c in range(cols[j]):
            P[j, c, :] = 0.0
            for r in range(R):
                w = theta[off + r + c * R]
                for i in range(N):
                    P[j, c, i] += w * A[j, r, i]


@jit(inline="never")
def _backward(theta, rows, cols, offsets, out_scale, act, A, P, B, Bn, jac):
    """jac[i, o, :] = ∂Φ_o/∂θ at every point, from B = ∂Φ/∂Φ_j (back to front)."""
    L, n_out, N = len(rows), cols[len(rows) - 1], A.shape[2]
    B[:, :, :] = 0.0
    for o in range(n_out):
        B[o, o, :] = out_scale[o]
    for j in range(L - 1, -1, -1):
        R, C, off = rows[j], cols[j], offsets[j]
        for o in range(n_out):
            for c in range(C):
                for r in range(R):
                    for i in range(N):
                        jac[i, o, off + c * R + r] = B[o, c, i] * A[j, r, i]
        if j == 0:
            break
        for o in range(n_out):  # B ← (B v_jᵀ[:, :w]) ⊙ σ′(Φ_{j-1}); the bias row has none
            for r in range(R - 1):
                Bn[o, r, :] = 0.0
                for c in range(C):
                    w = theta[off + r + c * R]
                    for i in range(N):
                        Bn[o, r, i] += B[o, c, i] * w
                for i in range(N):
                    Bn[o, r, i] *= _dact(P[j - 1, r, i], A[j, r, i], act)
        B[:, : R - 1, :] = Bn[:, : R - 1, :]


@jit
def forward_jacobian_kernel(X, theta, net, act, want_jac):
    """Φ (N, n_out) and, if ``want_jac``, Φ′ (N, n_out, ρ); loops innermost over the points.
    ``net`` = (rows, cols, offsets, center, scale, out_scale) (``DNN.kernel_args``): the
    layer shapes and the fixed scaling of dnn.py (c, s_in, s_out)."""
    rows, cols, offsets, center, scale, out_scale = net
    N, L = X.shape[0], len(rows)
    n_out = cols[L - 1]
    width = max(rows.max(), cols.max())
    A = np.empty((L, width, N))
    P = np.empty((L, width, N))
    _forward(X, theta, rows, cols, offsets, center, scale, act, A, P)
    phi = np.ascontiguousarray(P[L - 1, :n_out, :].T) * out_scale
    jac = np.empty((N, n_out, offsets[L] if want_jac else 0))  # every entry is written
    if want_jac:
        B = np.empty((n_out, width, N))
        Bn = np.empty((n_out, width, N))
        _backward(theta, rows, cols, offsets, out_scale, act, A, P, B, Bn, jac)
    return phi, jac


def available() -> bool:
    """True when the kernel runs compiled (not under ``LBCL_MJ_NO_JIT=1``)."""
    return ENABLED

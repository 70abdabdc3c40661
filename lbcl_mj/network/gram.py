"""S = Σ_i Φ′ᵀ(X_i, θ̂)Φ′(X_i, θ̂) by the layers' Kronecker structure — the stack term of eq.
(AdaptiveGamma) in fewer products than its rank-k update, for the networks past the small ones.

Layer j's columns of Φ′ at a point are B_j ⊗ φ_jᵀ (kernel.py): Φ′_o,(j,c,r) = B_j[o, c]·φ_j[r],
B_j = ∂Φ/∂Φ_j (n × C_j), φ_j the augmented activation (R_j numbers, the bias 1 last). So the
block of S between layers j and k is

    S[(j,c,r), (k,c′,r′)] = Σ_i G_i[c, c′]·H_i[r, r′],   G_i = B_jᵀB_k,  H_i = φ_j φ_kᵀ,

one matrix product over the N points, T = 𝒢ℋᵀ, of the G's (C_j·C_k rows) and the H's (R_j·R_k
rows), whose entries are then put in their places. On a diagonal block both G_i and H_i are
symmetric: only their upper triangles are stacked, a quarter of the products. For [20, 20] at
n = 2 (ρ = 562) that is 23 M multiply-adds against the rank-k update's 63 M; at n = 1 the
off-diagonal blocks cost what they did, the diagonal ones half (docs/speed.md has the times).

The factors are read where the kernel left them: φ_j in its work array
(:func:`~lbcl_mj.network.kernel.activations`), B_j in Φ′'s bias columns (φ_j[R_j − 1] = 1, so
those columns hold B_j itself). The result is S up to round-off (summed in another order);
a test holds it to the rank-k update. Below :data:`KRONECKER_MIN` the rank-k update's own small
path is faster (half the time at ρ = 28) and the step keeps it, bit for bit.
"""

from __future__ import annotations

import numpy as np

from lbcl_mj._blas import SMALL
from lbcl_mj._jit import ENABLED, jit

Array = np.ndarray
KRONECKER_MIN = SMALL + 1  # ρ from which the step forms S by this module


@jit
def _pair_sizes(rows: Array, cols: Array, j: int, k: int):
    """(P, Q): the rows of 𝒢 and ℋ for the layers j ≤ k (upper triangles when j = k)."""
    if j == k:
        return cols[j] * (cols[j] + 1) // 2, rows[j] * (rows[j] + 1) // 2
    return cols[j] * cols[k], rows[j] * rows[k]


@jit
def work_size(net, N: int) -> int:
    """Length of the flat work array :func:`kron_gram` needs for N points."""
    rows, cols = net[0], net[1]
    size = 0
    for j in range(len(rows)):
        for k in range(j, len(rows)):
            P, Q = _pair_sizes(rows, cols, j, k)
            size = max(size, (P + Q) * N + P * Q)
    return size


@jit
def _stack_factors(rows, cols, offsets, j, k, A, jt, G, H) -> None:
    """G[p] = (B_jᵀB_k)[c, c′] and H[q] = (φ_j φ_kᵀ)[r, r′] at every point, p and q running over
    (c, c′) and (r, r′) row by row (c ≤ c′ and r ≤ r′ when j = k)."""
    n, N, diag = jt.shape[1], jt.shape[2], j == k
    Rj, Rk, oj, ok = rows[j], rows[k], offsets[j], offsets[k]
    p = 0
    for c in range(cols[j]):
        for c2 in range(c if diag else 0, cols[k]):
            g = G[p]
            g[:] = 0.0
            for o in range(n):  # B's entries: Φ′'s bias columns
                b1, b2 = jt[oj + c * Rj + Rj - 1, o], jt[ok + c2 * Rk + Rk - 1, o]
                for i in range(N):
                    g[i] += b1[i] * b2[i]
            p += 1
    q = 0
    for r in range(Rj):
        for r2 in range(r if diag else 0, Rk):
            h, a1, a2 = H[q], A[j, r], A[k, r2]
            for i in range(N):
                h[i] = a1[i] * a2[i]
            q += 1


@jit
def _place(rows, cols, offsets, j, k, T, S) -> None:
    """The block (j, k) of S and its mirror (k, j) from T = 𝒢ℋᵀ."""
    Rj, Cj, oj = rows[j], cols[j], offsets[j]
    if j == k:  # T[(c ≤ c′), (r ≤ r′)] gives S at (c,r; c′,r′), (c,r′; c′,r) and their mirrors
        p = 0
        for c in range(Cj):
            for c2 in range(c, Cj):
                t, q = T[p], 0
                for r in range(Rj):
                    for r2 in range(r, Rj):
                        v = t[q]
                        a, b = oj + c * Rj + r, oj + c2 * Rj + r2
                        S[a, b], S[b, a] = v, v
                        a, b = oj + c * Rj + r2, oj + c2 * Rj + r
                        S[a, b], S[b, a] = v, v
                        q += 1
                p += 1
        return
    Rk, Ck, ok = rows[k], cols[k], offsets[k]
    for c in range(Cj):
        for c2 in range(Ck):
            t = T[c * Ck + c2]
            for r in range(Rj):
                a = oj + c * Rj + r
                for r2 in range(Rk):
                    b = ok + c2 * Rk + r2
                    v = t[r * Rk + r2]
                    S[a, b], S[b, a] = v, v


def _kron_gram_loops(net, A: Array, jt: Array, work: Array, S: Array) -> None:
    """S ← Σ_i Φ′ᵢᵀΦ′ᵢ (ρ, ρ), symmetric, in place, from the kernel's factors over N points:
    ``A`` (L, width, N) its augmented activations, ``jt`` (ρ, n, N) Φ′ transposed; ``work``: a
    flat array of at least :func:`work_size` numbers. ``net`` as the kernel's."""
    rows, cols, offsets = net[0], net[1], net[2]
    N = jt.shape[2]
    for j in range(len(rows)):
        for k in range(j, len(rows)):
            P, Q = _pair_sizes(rows, cols, j, k)
            G = work[: P * N].reshape((P, N))
            H = work[P * N : (P + Q) * N].reshape((Q, N))
            T = work[(P + Q) * N : (P + Q) * N + P * Q].reshape((P, Q))
            _stack_factors(rows, cols, offsets, j, k, A, jt, G, H)
            np.dot(G, H.T, T)  # T ← G Hᵀ
            _place(rows, cols, offsets, j, k, T, S)


def _kron_gram_numpy(net, A: Array, jt: Array, work: Array, S: Array) -> None:
    """The same blocks with numpy's products (interpreted, the loops would take seconds): every
    block in full, T reshaped (c, c′, r, r′) → (c, r; c′, r′)."""
    rows, cols, offsets = net[0], net[1], net[2]
    L = len(rows)
    B = [jt[offsets[j] + rows[j] - 1 : offsets[j + 1] : rows[j]] for j in range(L)]  # (C, n, N)
    for j in range(L):
        for k in range(j, L):
            G = np.einsum("con,don->cdn", B[j], B[k]).reshape(cols[j] * cols[k], -1)
            H = np.einsum("rn,sn->rsn", A[j, : rows[j]], A[k, : rows[k]])
            T = G @ H.reshape(rows[j] * rows[k], -1).T
            block = T.reshape(cols[j], cols[k], rows[j], rows[k]).transpose(0, 2, 1, 3)
            block = block.reshape(cols[j] * rows[j], cols[k] * rows[k])
            if j == k:  # symmetric to the bit, as the compiled path writes it
                block = np.triu(block) + np.triu(block, 1).T
            sj, sk = slice(offsets[j], offsets[j + 1]), slice(offsets[k], offsets[k + 1])
            S[sj, sk] = block
            S[sk, sj] = block.T


kron_gram = jit(_kron_gram_loops) if ENABLED else _kron_gram_numpy  # S (see _kron_gram_loops)

"""The linear algebra the compiled step does in place: a symmetric rank-k update and a Cholesky
factorisation through BLAS/LAPACK — what numba's ``np.linalg`` does not offer (it has no
``syrk``, and its ``cholesky`` copies into a new array) — and the factor's solves. Everything
else is numpy's, as numba compiles it (``np.dot``, ``np.linalg.eigvalsh``): the numerics rule,
docs/contributing.md.

Both work on C-ordered arrays, stated in their terms:

- :func:`gram_update` — C ← β C + α Jt Jtᵀ for Jt (ρ, m) (dsyrk: half the flops of Jt @ Jtᵀ);
  the full symmetric C is written. While ρ ≤ :data:`SMALL` and Jt fits in a core's cache
  (ρ·m ≤ :data:`SMALL_WORK`: the control step's stack) the lower triangle's ρ(ρ+1)/2 dot
  products are computed here instead, eight at a time (vectorised, summed in the order the
  compiler chooses): OpenBLAS's dsyrk is no faster than a full product there, and this is
  1.5–2 × faster; for larger Jt (the oracle's thousands of points) dsyrk's cache blocking
  wins (docs/speed.md).
- :func:`cholesky_lower` — A's lower triangle ← L with L Lᵀ = A (dpotrf, in place; the strict
  upper triangle is left as it was); returns LAPACK's info (0, or k > 0: A is not positive
  definite, its leading k × k minor is not);
- :func:`cholesky_solve` — (L Lᵀ)⁻¹ x by two triangular solves, in place;

Compiled, they call scipy's BLAS/LAPACK (the library numba's own linear algebra uses) by
symbol: the routines' addresses are registered with LLVM under names of ours when this
module is imported, so compiled code refers to a name, never to an address, and stays
cacheable. Under ``LBCL_MJ_NO_JIT=1`` the same routines are called through
``scipy.linalg.blas``/``lapack``.
"""

from __future__ import annotations

import numpy as np

from lbcl_mj._jit import ENABLED, jit

Array = np.ndarray
UPPER = ord("U")  # Fortran's upper triangle is C's lower one
SMALL = 40  # ρ up to which gram_update sums its dot products itself (docs/speed.md) …
SMALL_WORK = 32768  # … while Jt holds at most this many numbers (256 kB)
TRANS = ord("T")

if ENABLED:
    import llvmlite.binding as llvm
    from llvmlite import ir
    from numba import types
    from numba.core import cgutils
    from numba.extending import get_cython_function_address, intrinsic

    _SOURCES = {
        "dsyrk": "scipy.linalg.cython_blas",
        "dpotrf": "scipy.linalg.cython_lapack",
    }
    for _name, _module in _SOURCES.items():
        llvm.add_symbol(f"lbcl_mj_{_name}", get_cython_function_address(_module, _name))

    def _codegen(symbol: str, kinds: str, info: bool):
        """A call of the Fortran routine ``symbol`` with every argument by address; kinds per
        argument: c = a character (its code), i = an integer, d = a double, a = an array's
        data; ``info``: a trailing integer output, returned."""

        def codegen(context, builder, sig, args):
            ptrs = []
            for kind, ty, val in zip(kinds, sig.args, args, strict=True):
                if kind == "a":
                    data = context.make_array(ty)(context, builder, val).data
                    ptrs.append(builder.bitcast(data, ir.DoubleType().as_pointer()))
                    continue
                target = {"c": types.int8, "i": types.int32, "d": types.float64}[kind]
                ptrs.append(
                    cgutils.alloca_once_value(builder, context.cast(builder, val, ty, target))
                )
            out = cgutils.alloca_once_value(builder, ir.Constant(ir.IntType(32), 0))
            if info:
                ptrs.append(out)
            fnty = ir.FunctionType(ir.VoidType(), [p.type for p in ptrs])
            builder.call(cgutils.get_or_insert_function(builder.module, fnty, symbol), ptrs)
            return builder.sext(builder.load(out), ir.IntType(64))

        return codegen

    @intrinsic
    def _dsyrk(typingctx, uplo, trans, n, k, alpha, a, lda, beta, c, ldc):
        sig = types.int64(uplo, trans, n, k, alpha, a, lda, beta, c, ldc)
        return sig, _codegen("lbcl_mj_dsyrk", "cciidaidai", False)

    @intrinsic
    def _dpotrf(typingctx, uplo, n, a, lda):
        return types.int64(uplo, n, a, lda), _codegen("lbcl_mj_dpotrf", "ciai", True)

else:
    from scipy.linalg import blas, lapack

    def _dsyrk(uplo, trans, n, k, alpha, a, lda, beta, c, ldc):
        # Fortran's view of C-ordered a (ρ, m) is aᵀ; c is symmetric, so its view is c
        c.T[:, :] = blas.dsyrk(alpha, a.T, beta=beta, c=c.T, trans=1, lower=0)
        return 0

    def _dpotrf(uplo, n, a, lda):
        factor, info = lapack.dpotrf(a.T, lower=0, clean=0)
        a.T[:, :] = factor
        return int(info)


@jit
def _put(C: Array, a: int, b: int, s: float, alpha: float, beta: float) -> None:
    """C[a, b] = C[b, a] ← β C[a, b] + α s (b ≤ a: C's lower triangle is the one read)."""
    v = alpha * s if beta == 0.0 else beta * C[a, b] + alpha * s
    C[a, b] = v
    C[b, a] = v


@jit
def _dot(x: Array, y: Array) -> float:
    s = 0.0
    for i in range(x.shape[0]):
        s += x[i] * y[i]
    return s


def _gram_loops(Jt: Array, C: Array, alpha: float, beta: float) -> None:
    """The small path of :func:`gram_update`: the lower triangle's dot products, by blocks of
    two rows × four rows of Jt — eight running sums, each number loaded serving four or two
    of them (one dot product at a time loads two numbers per multiply-add, and the loads
    bound it) — the few left at the diagonal one by one; mirrored."""
    rho, m = Jt.shape
    for a in range(0, rho - 1, 2):  # rows a, a + 1: columns 0 … a + 1
        r0, r1 = Jt[a], Jt[a + 1]
        b = 0
        while b + 4 <= a + 2:
            q0, q1, q2, q3 = Jt[b], Jt[b + 1], Jt[b + 2], Jt[b + 3]
            s00 = s01 = s02 = s03 = s10 = s11 = s12 = s13 = 0.0
            for i in range(m):
                x0, x1 = r0[i], r1[i]
                y0, y1, y2, y3 = q0[i], q1[i], q2[i], q3[i]
                s00 += x0 * y0
                s01 += x0 * y1
                s02 += x0 * y2
                s03 += x0 * y3
                s10 += x1 * y0
                s11 += x1 * y1
                s12 += x1 * y2
                s13 += x1 * y3
            _put(C, a, b, s00, alpha, beta)
            _put(C, a, b + 1, s01, alpha, beta)
            _put(C, a, b + 2, s02, alpha, beta)
            if b + 3 <= a:
                _put(C, a, b + 3, s03, alpha, beta)
            _put(C, a + 1, b, s10, alpha, beta)
            _put(C, a + 1, b + 1, s11, alpha, beta)
            _put(C, a + 1, b + 2, s12, alpha, beta)
            _put(C, a + 1, b + 3, s13, alpha, beta)
            b += 4
        for c in range(b, a + 2):
            if c <= a:
                _put(C, a, c, _dot(r0, Jt[c]), alpha, beta)
            _put(C, a + 1, c, _dot(r1, Jt[c]), alpha, beta)
    if rho % 2:  # the last row of an odd ρ
        a = rho - 1
        for c in range(rho):
            _put(C, a, c, _dot(Jt[a], Jt[c]), alpha, beta)


if ENABLED:  # its own function: fastmath applies to it alone
    _gram_small = jit(_gram_loops, inline="never", fastmath=True)
else:  # interpreted, the loops would take seconds per step: numpy's product instead

    def _gram_small(Jt: Array, C: Array, alpha: float, beta: float) -> None:
        G = Jt @ Jt.T
        C[:, :] = alpha * G if beta == 0.0 else beta * C + alpha * G


@jit
def gram_update(Jt: Array, C: Array, alpha: float, beta: float) -> None:
    """C ← β C + α Jt Jtᵀ, in place, symmetric (Jt (ρ, m) and C (ρ, ρ) C-contiguous)."""
    rho, m = Jt.shape
    if m == 0:
        C *= beta
        return
    if rho <= SMALL and rho * m <= SMALL_WORK:
        _gram_small(Jt, C, alpha, beta)
        return
    _dsyrk(UPPER, TRANS, rho, m, alpha, Jt, m, beta, C, rho)
    for a in range(rho):  # dsyrk wrote C's lower triangle: mirror it
        for b in range(a + 1, rho):
            C[a, b] = C[b, a]


@jit
def cholesky_lower(A: Array) -> int:
    """A's lower triangle ← L, L Lᵀ = A, in place (A (ρ, ρ) C-contiguous, symmetric); returns
    0, or k > 0 when A is not positive definite (then A's lower triangle is partly overwritten)."""
    return _dpotrf(UPPER, A.shape[0], A, A.shape[0])


@jit
def cholesky_solve(L: Array, x: Array, out: Array) -> None:
    """out ← (L Lᵀ)⁻¹ x for L's lower triangle (the rest of L is not read); out may be x.
    Forward, then backward substitution, by rows of L (BLAS's dtrsv measured 2× slower in the
    step, docs/speed.md)."""
    rho = L.shape[0]
    out[:] = x
    for i in range(rho):
        s = out[i]
        for j in range(i):
            s -= L[i, j] * out[j]
        out[i] = s / L[i, i]
    for i in range(rho - 1, -1, -1):
        out[i] /= L[i, i]
        zi = out[i]
        for j in range(i):
            out[j] -= L[i, j] * zi

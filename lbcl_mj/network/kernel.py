"""Compiled (numba) kernel for Φ and Φ′ over a batch: the hot path of every control step.

Same math as :class:`lbcl_mj.network.dnn.DNN`'s numpy path (the reference), layer by layer
over the whole batch (the loops over the points are innermost, so they vectorise): forward
through the layers keeping the augmented activations φ_j, then B = ∂Φ/∂Φ_j from the output
back, writing Φ′_j = B (I ⊗ φ_jᵀ) into the column-major θ layout. tanh is computed from one
exp (:func:`_tanh`). A test keeps the two paths within 1e-12. Under ``LBCL_MJ_NO_JIT=1`` the
same source runs interpreted, but for that exp: an elementary function of fused multiply-adds,
compiled in both runtimes (``_jit.primitive``).

Φ′ is written transposed, as Jt (ρ, n_out, N) — point index innermost, so every store of the
backward pass is a contiguous run — which is also the layout ΣΦ′ᵀΦ′ = Jt Jtᵀ wants (the
control step's stack, the oracle's sample). :func:`forward_jacobian_into` takes its work
arrays from the caller, so neither allocates per evaluation; :func:`forward_jacobian_kernel`
returns the (N, n_out, ρ) layout of :class:`~lbcl_mj.network.dnn.DNN`.
"""

from __future__ import annotations

import math
import weakref

import numpy as np

from lbcl_mj._jit import ENABLED, jit, primitive  # first: it sets numba's cache folder

# isort: split
import numba
from numba import types
from numba.extending import intrinsic

Array = np.ndarray
ACT_IDS = {"tanh": 0, "sigmoid": 1, "swish": 2}
RBF_ID = 3  # in the activation slot: the Gaussian RBF network's branch (network/rbf.py)
REGRESSOR_ID = 4  # … a model of known structure, its features in Python (network/regressor.py)
# key → the Python features of a live Regressor (its kernel_args' rows[0]); weak, so a run's
# model — and the plant truth it holds — goes with the run
FEATURES: weakref.WeakValueDictionary = weakref.WeakValueDictionary()


def features_callback(key, X, theta, want_jac, phi, jt) -> None:
    """Φ and Φ′ of the registered Regressor ``key`` (called from compiled code, objmode)."""
    FEATURES[int(key)].evaluate_into(X, theta, bool(want_jac), phi, jt)


LOG2E = 1.4426950408889634  # log2(e)
LN2_HI = 6.93147180369123816490e-01  # ln 2 to 32 bits: k·LN2_HI is exact for |k| < 2²¹
LN2_LO = 1.90821492927058770002e-10  # ln 2 − LN2_HI
MAGIC = 6755399441055744.0  # 1.5·2⁵²: v + MAGIC rounds v to an integer kept in the low bits
MAGIC_BITS = 0x4338000000000000  # the bit pattern of MAGIC
TANH_CAP = 20.0  # |y| at and above which tanh y rounds to ±1 (tanh 20 = 1 − 8e-18)


@intrinsic
def fma(typingctx, a, b, c):
    """a·b + c rounded once (IEEE 754's fusedMultiplyAdd): LLVM's ``llvm.fma``, one
    instruction on a CPU with FMA, which vectorises in a loop over points."""
    if not (a == b == c == types.float64):
        return None

    def codegen(context, builder, signature, args):
        return builder.fma(*args)

    return types.float64(types.float64, types.float64, types.float64), codegen


@primitive
def _exp_split(x: float):
    """exp(x) = p·2^k for 0 ≤ x ≤ 2·TANH_CAP: (the rounding sum t = x log2 e + MAGIC, from
    whose bits k is read, and p). Cody–Waite reduction r = x − k ln 2 (|r| ≤ ln2/2), then
    exp(r) by its degree-13 Taylor polynomial (truncation < 5e-18 relative) in Horner's form,
    each step one fused multiply-add (:func:`fma`, one rounding, and a quarter faster on the paper's
    stack than separate multiplies and adds). Only arithmetic, no branch and no libm
    call: a loop over points of it vectorises. An elementary function, compiled in both
    runtimes (``_jit.primitive``)."""
    t = x * LOG2E + MAGIC
    k = t - MAGIC  # round(x log2 e), exactly
    r = (x - k * LN2_HI) - k * LN2_LO
    q = 1.0 / 6227020800.0  # 1/13!
    q = fma(q, r, 1.0 / 479001600.0)
    q = fma(q, r, 1.0 / 39916800.0)
    q = fma(q, r, 1.0 / 3628800.0)
    q = fma(q, r, 1.0 / 362880.0)
    q = fma(q, r, 1.0 / 40320.0)
    q = fma(q, r, 1.0 / 5040.0)
    q = fma(q, r, 1.0 / 720.0)
    q = fma(q, r, 1.0 / 120.0)
    q = fma(q, r, 1.0 / 24.0)
    q = fma(q, r, 1.0 / 6.0)
    q = fma(q, r, 0.5)
    q = fma(q, r, 1.0)
    return t, fma(q, r, 1.0)


@jit
def _tanh_of(y: float, e: float) -> float:
    """tanh(y) = ±(1 − 2/(e + 1)) from e = exp(2 min(|y|, TANH_CAP)); NaN stays NaN."""
    t = 1.0 - 2.0 / (e + 1.0)
    t = t if y >= 0.0 else -t
    return t if y == y else y


@jit
def _capped(y: float) -> float:
    """2 min(|y|, TANH_CAP), and 2 TANH_CAP for NaN (its result is replaced by NaN)."""
    a = abs(y)
    return 2.0 * (a if a < TANH_CAP else TANH_CAP)


@jit
def _tanh(y: float) -> float:
    """tanh(y) = 1 − 2/(e^{2|y|} + 1), odd, with the exp of :func:`_exp_split` (docs/speed.md).

    Absolute error ≤ 3e-16 (relative accuracy is lost only where |tanh y| < 1e-16 matters
    nowhere downstream); NaN stays NaN. Equal, bit for bit, to :func:`_tanh_row`.
    """
    t, p = _exp_split(_capped(y))
    return _tanh_of(y, math.ldexp(p, int(t - MAGIC)))


@jit
def _tanh_row(y: Array, c: float, out: Array, two: Array) -> None:
    """out[i] = tanh(c·y[i]) over a row, in three vectorising passes; ``two``: scratch of the
    row's length (it ends holding 2^k)."""
    N = y.shape[0]
    for i in range(N):
        two[i], out[i] = _exp_split(_capped(c * y[i]))
    bits = two.view(np.int64)
    for i in range(N):  # 2^k from the bits of t: k sits in the low bits of t's mantissa
        bits[i] = (bits[i] - MAGIC_BITS + 1023) << 52
    for i in range(N):
        out[i] = _tanh_of(c * y[i], out[i] * two[i])


@jit
def _act_row(y: Array, out: Array, act: int, two: Array) -> None:
    """out = σ(y) over a row (tanh, sigmoid = (1 + tanh(y/2))/2, swish = y·sigmoid)."""
    if act == 0:
        _tanh_row(y, 1.0, out, two)
        return
    _tanh_row(y, 0.5, out, two)
    for i in range(y.shape[0]):
        s = 0.5 * (1.0 + out[i])
        out[i] = s if act == 1 else y[i] * s


@jit
def _dact(y: float, a: float, act: int) -> float:
    """σ′(y), reusing a = σ(y) where it gives σ′ directly (tanh, sigmoid)."""
    if act == 0:
        return 1.0 - a * a
    if act == 1:
        return a * (1.0 - a)
    s = 0.5 * (1.0 + _tanh(0.5 * y))
    return s + y * s * (1.0 - s)


# The network's two loops are called from three compiled sites: compiled once (lbcl_mj/_jit.py).
# error_model="numpy": a float division by zero would give ±inf, as IEEE 754 says, instead of
# numba's check and exception — none can happen here (tanh divides by e + 1 ≥ 2), and without
# the check the tanh's loop over the points vectorises (the same results, bit for bit).
@jit(inline="never", error_model="numpy")
def _forward(X, theta, rows, cols, offsets, center, scale, act, A, P, two):
    """A[j, r, i] = φ_j[r] (φ_0 = X_a, scaled; last row the bias 1), P[j, c, i] = Φ̃_j[c];
    ``two``: scratch of N numbers."""
    N, L = X.shape[0], len(rows)
    for r in range(rows[0] - 1):
        for i in range(N):
            A[0, r, i] = (X[i, r] - center[r]) * scale[r]
    for j in range(L):
        R, off = rows[j], offsets[j]
        if j > 0:
            for r in range(R - 1):
                _act_row(P[j - 1, r, :N], A[j, r, :N], act, two)
        A[j, R - 1, :] = 1.0
        for c in range(cols[j]):
            w = theta[off + c * R]
            for i in range(N):
                P[j, c, i] = w * A[j, 0, i]
            for r in range(1, R):
                w = theta[off + r + c * R]
                for i in range(N):
                    P[j, c, i] += w * A[j, r, i]


@jit(inline="never", error_model="numpy")
def _backward(theta, rows, cols, offsets, out_scale, act, A, P, B, Bn, jt):
    """jt[:, o, i] = ∂Φ_o/∂θ at every point i, from B = ∂Φ/∂Φ_j (back to front; Bn copied
    into B at each layer by a loop — faster than a slice assignment, and than the two names
    swapped, which kept LLVM from vectorising the loops that read them)."""
    L, n_out, N = len(rows), cols[len(rows) - 1], A.shape[2]
    B[:, :n_out, :] = 0.0
    for o in range(n_out):
        B[o, o, :] = out_scale[o]
    for j in range(L - 1, -1, -1):
        R, C, off = rows[j], cols[j], offsets[j]
        for o in range(n_out):
            for c in range(C):
                for r in range(R):
                    row = jt[off + c * R + r, o]
                    for i in range(N):
                        row[i] = B[o, c, i] * A[j, r, i]
        if j == 0:
            break
        for o in range(n_out):  # B ← (B v_jᵀ[:, :w]) ⊙ σ′(Φ_{j-1}); the bias row has none
            for r in range(R - 1):
                w = theta[off + r]
                for i in range(N):
                    Bn[o, r, i] = B[o, 0, i] * w
                for c in range(1, C):
                    w = theta[off + r + c * R]
                    for i in range(N):
                        Bn[o, r, i] += B[o, c, i] * w
                for i in range(N):
                    Bn[o, r, i] *= _dact(P[j - 1, r, i], A[j, r, i], act)
        for o in range(n_out):
            for r in range(R - 1):
                for i in range(N):
                    B[o, r, i] = Bn[o, r, i]


@jit
def work_size(net, N: int) -> int:
    """Length of the flat work array :func:`forward_jacobian_into` needs for N points."""
    rows, cols = net[0], net[1]
    L, width, n_out = len(rows), max(rows.max(), cols.max()), cols[len(rows) - 1]
    return 2 * L * width * N + 2 * n_out * width * N + N


@jit
def activations(net, N: int, work: Array) -> Array:
    """The augmented activations φ_j (L, width, N) — A of :func:`_forward`, rows past R_j
    unused — as the last :func:`forward_jacobian_into` over N points left them in ``work``
    (the Kronecker Gram's factors, network/gram.py)."""
    rows, cols = net[0], net[1]
    L, width = len(rows), max(rows.max(), cols.max())
    return work[: L * width * N].reshape((L, width, N))


@jit(inline="never", error_model="numpy")
def _rbf_into(X, theta, net, want_jac, work, phi, jt):
    """The Gaussian RBF network of network/rbf.py: ψ_m(X_i) into ``work`` (M, N), Φ =
    Wᵀψ ⊙ out_scale into ``phi`` and Φ′ = I_n ⊗ ψᵀ (scaled) into ``jt`` (ρ, n_out, N); ``net``
    as ``RBF.kernel_args`` packs it (rows = [M], center the centres row by row, scale =
    [1/h; 1/(2σ²)])."""
    rows, cols, _, center, scale, out_scale = net
    M, n_out, N, d = rows[0], cols[0], X.shape[0], X.shape[1]
    half = scale[d]
    psi = work[: M * N].reshape((M, N))
    for m in range(M):
        for i in range(N):
            acc = 0.0
            for k in range(d):
                z = (X[i, k] - center[m * d + k]) * scale[k]
                acc += z * z
            psi[m, i] = np.exp(-half * acc)
    for o in range(n_out):
        for i in range(N):
            acc = 0.0
            for m in range(M):
                acc += theta[o * M + m] * psi[m, i]
            phi[i, o] = acc * out_scale[o]
    if want_jac:
        for r in range(M * n_out):
            for o in range(n_out):
                for i in range(N):
                    jt[r, o, i] = 0.0
        for o in range(n_out):
            for m in range(M):
                for i in range(N):
                    jt[o * M + m, o, i] = psi[m, i] * out_scale[o]


if ENABLED:

    @jit(inline="never", nogil=False)  # object mode holds the GIL
    def _features_into(X, theta, net, want_jac, phi, jt):
        """A Regressor's Φ and Φ′ (network/regressor.py), computed in Python: compiled code
        takes the GIL for the call (numba's object mode), once per control step."""
        key = net[0][0]
        with numba.objmode():
            features_callback(key, X, theta, want_jac, phi, jt)

else:

    def _features_into(X, theta, net, want_jac, phi, jt):
        """The interpreted twin of the compiled one: the same Python call."""
        features_callback(net[0][0], X, theta, want_jac, phi, jt)


@jit
def forward_jacobian_into(X, theta, net, act, want_jac, work, phi, jt):
    """Φ into ``phi`` (N, n_out) and, if ``want_jac``, Φ′ transposed into ``jt``
    (ρ, n_out, N); ``work``: a flat array of at least :func:`work_size` numbers. ``net`` =
    (rows, cols, offsets, center, scale, out_scale) (``DNN.kernel_args``): the layer shapes
    and the fixed scaling of dnn.py (c, s_in, s_out) — or, with ``act`` = :data:`RBF_ID`, the
    RBF network's arrays in the same slots (:func:`_rbf_into`)."""
    if act == RBF_ID:
        _rbf_into(X, theta, net, want_jac, work, phi, jt)
        return
    if act == REGRESSOR_ID:
        _features_into(X, theta, net, want_jac, phi, jt)
        return
    rows, cols, offsets, center, scale, out_scale = net
    N, L = X.shape[0], len(rows)
    n_out, width = cols[L - 1], max(rows.max(), cols.max())
    a, b = L * width * N, n_out * width * N
    A = activations(net, N, work)
    P = work[a : 2 * a].reshape((L, width, N))
    two = work[2 * a + 2 * b : 2 * a + 2 * b + N]
    _forward(X, theta, rows, cols, offsets, center, scale, act, A, P, two)
    for o in range(n_out):
        for i in range(N):
            phi[i, o] = P[L - 1, o, i] * out_scale[o]
    if want_jac:
        B = work[2 * a : 2 * a + b].reshape((n_out, width, N))
        Bn = work[2 * a + b : 2 * a + 2 * b].reshape((n_out, width, N))
        _backward(theta, rows, cols, offsets, out_scale, act, A, P, B, Bn, jt)


@jit
def forward_jacobian_kernel(X, theta, net, act, want_jac):
    """Φ (N, n_out) and, if ``want_jac``, Φ′ (N, n_out, ρ); loops innermost over the points."""
    N, n_out, rho = X.shape[0], net[1][len(net[1]) - 1], net[2][len(net[2]) - 1]
    phi = np.empty((N, n_out))
    jt = np.empty((rho if want_jac else 0, n_out, N))
    forward_jacobian_into(X, theta, net, act, want_jac, np.empty(work_size(net, N)), phi, jt)
    return phi, np.ascontiguousarray(jt.transpose((2, 1, 0)))


def available() -> bool:
    """True when the kernel runs compiled (not under ``LBCL_MJ_NO_JIT=1``)."""
    return ENABLED

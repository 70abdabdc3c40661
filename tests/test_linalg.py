"""The step's in-place linear algebra (lbcl_mj/_blas.py) and the network kernel's exp/tanh and
transposed Jacobian (network/kernel.py) and the Kronecker Gram (network/gram.py), against
numpy."""

from __future__ import annotations

from fractions import Fraction

import numba
import numpy as np
import pytest

from lbcl_mj import DNN
from lbcl_mj._blas import (
    SMALL,
    SMALL_WORK,
    cholesky_lower,
    cholesky_solve,
    gram_update,
)
from lbcl_mj.laws.excitation import stack_information, stacked
from lbcl_mj.network import kernel
from lbcl_mj.network.gram import _kron_gram_numpy, kron_gram
from lbcl_mj.network.gram import work_size as gram_work_size
from lbcl_mj.network.kernel import _tanh, _tanh_row, activations, forward_jacobian_into, work_size

SHAPES = [(1, 3), (5, 7), (27, 400), (28, 400), (SMALL, SMALL_WORK // SMALL), (SMALL, 4000)]
SHAPES += [(63, 1400), (90, 30)]


@pytest.mark.parametrize(("rho", "m"), SHAPES)  # both of gram_update's paths, thin and thick
def test_gram_update_is_beta_c_plus_alpha_jt_jtt_and_symmetric(rho, m):
    rng = np.random.default_rng(rho * m)
    Jt = rng.normal(size=(rho, m))
    C0 = rng.normal(size=(rho, rho))
    C0 = C0 + C0.T
    C = C0.copy()
    gram_update(Jt, C, 0.3, 0.7)
    expected = 0.7 * C0 + 0.3 * Jt @ Jt.T
    np.testing.assert_allclose(C, expected, rtol=0, atol=1e-13 * np.abs(expected).max())
    assert np.array_equal(C, C.T)
    C[:] = np.nan  # β = 0 never reads C
    gram_update(Jt, C, 1.0, 0.0)
    np.testing.assert_allclose(C, Jt @ Jt.T, rtol=0, atol=1e-13 * m)


def test_stack_information_of_either_layout_is_the_sum_of_jtj():
    jac = np.random.default_rng(3).normal(size=(9, 3, 11))  # (N, n, ρ)
    expected = sum(J.T @ J for J in jac)
    np.testing.assert_allclose(stack_information(jac), expected, atol=1e-12)
    Jt = stacked(jac)  # (ρ, n·N), column o·N + i
    assert Jt.shape == (11, 27) and np.array_equal(Jt[:, 2 * 9 + 4], jac[4, 2])


@pytest.mark.parametrize("rho", [1, 6, 28, 182])
def test_cholesky_in_place_and_its_solves(rho):
    rng = np.random.default_rng(rho)
    B = rng.normal(size=(rho, 2 * rho))
    A = B @ B.T + 0.1 * np.eye(rho)
    L = A.copy()
    assert cholesky_lower(L) == 0
    np.testing.assert_array_equal(np.triu(L, 1), np.triu(A, 1))  # the upper part untouched
    low = np.tril(L)
    np.testing.assert_allclose(low @ low.T, A, rtol=0, atol=1e-13 * np.abs(A).max())
    x, out = rng.normal(size=rho), np.empty(rho)
    cholesky_solve(L, x, out)
    np.testing.assert_allclose(out, np.linalg.solve(A, x), rtol=1e-9)
    A[-1, -1] = -1.0  # no longer positive definite: LAPACK's info names the failing minor
    assert cholesky_lower(A.copy()) == rho


def test_tanh_from_one_polynomial_exp_is_accurate_and_one_function():
    rng = np.random.default_rng(0)
    y = np.concatenate(
        [rng.normal(0, 3, 20000), rng.uniform(-30, 30, 2000), [0.0, -0.0, 19.99, 20.0, -20.0]]
    )
    y = np.concatenate([y, [np.nan, np.inf, -np.inf, 1e-300]])
    out, two = np.empty_like(y), np.empty_like(y)
    _tanh_row(y, 1.0, out, two)
    finite = np.isfinite(np.tanh(y))
    assert np.abs(out - np.tanh(y))[finite].max() <= 3e-16
    assert np.isnan(out[-4]) and out[-3] == 1.0 and out[-2] == -1.0
    scalar = np.array([_tanh(v) for v in y])
    assert np.array_equal(scalar, out, equal_nan=True)  # the step's scalar and row paths agree
    _tanh_row(y, 0.5, out, two)
    np.testing.assert_allclose(out[finite], np.tanh(0.5 * y[finite]), rtol=0, atol=3e-16)


def test_the_exps_fused_multiply_add_rounds_once():
    """kernel.fma = the exact rational a·b + c, rounded to nearest once (Fraction → float is
    correctly rounded), over random triples of mixed magnitudes and sign — and it is fused:
    (1 + 2⁻²⁷)² − 1 keeps the 2⁻⁵⁴ that a rounded product loses."""
    fma = numba.njit(lambda a, b, c: kernel.fma(a, b, c))
    rng = np.random.default_rng(7)
    triples = rng.normal(size=(20000, 3)) * 10.0 ** rng.integers(-30, 30, size=(20000, 3))
    triples[:5000, 2] = -triples[:5000, 0] * triples[:5000, 1]  # cancellation
    for a, b, c in triples:
        exact = float(Fraction(float(a)) * Fraction(float(b)) + Fraction(float(c)))
        assert fma(a, b, c) == exact, (a, b, c)
    a = 1.0 + 2.0**-27
    assert fma(a, a, -1.0) == 2.0**-26 + 2.0**-54 != a * a - 1.0


@pytest.mark.parametrize(("widths", "act"), [((2, 2, 2), "tanh"), ((4, 3), "swish")])
def test_transposed_kernel_is_the_jacobian_stacked(widths, act):
    net = DNN(4, list(widths), 2, act, "numpy")
    rng = np.random.default_rng(1)
    X, theta = rng.uniform(-1, 1, (37, 4)), rng.uniform(-1, 1, net.rho)
    args, (N, n) = net.kernel_args(), (len(X), net.n_out)
    phi, jt = np.full((N, n), np.nan), np.full((net.rho, n, N), np.nan)
    work = np.full(work_size(args, N) + 5, np.nan)  # a longer work array than needed is fine
    forward_jacobian_into(X, theta, args, net.act_id, True, work, phi, jt)
    ref_phi, ref_jac = net.forward_jacobian(X, theta)
    np.testing.assert_allclose(phi, ref_phi, rtol=0, atol=1e-12)
    np.testing.assert_allclose(jt.reshape(net.rho, n * N), stacked(ref_jac), rtol=0, atol=1e-12)


@pytest.mark.parametrize(
    ("n_in", "widths", "n_out", "act"),
    [(4, [10, 10], 2, "tanh"), (2, [8, 5, 7], 1, "sigmoid"), (6, [6, 4], 3, "swish"),
     (14, [3, 3], 7, "tanh")],
)  # fmt: skip
def test_kronecker_gram_is_the_sum_of_jtj(n_in, widths, n_out, act):
    """network/gram.py: S from the layers' factors = Σ_i Φ′ᵢᵀΦ′ᵢ of the reference Jacobian, every
    entry written and symmetric to the bit — compiled, and by its numpy path (LBCL_MJ_NO_JIT)."""
    net = DNN(n_in, widths, n_out, act, "numpy")
    rng = np.random.default_rng(len(widths) + n_out)
    N = 23  # fewer points than the work arrays hold, as in a stack that is still filling
    X, theta = rng.uniform(-1, 1, (N, n_in)), rng.uniform(-1, 1, net.rho)
    args = net.kernel_args()
    phi, jt = np.empty((N, n_out)), np.empty((net.rho, n_out, N))
    work = np.full(work_size(args, N + 7), np.nan)
    forward_jacobian_into(X, theta, args, net.act_id, True, work, phi, jt)
    expected = sum(J.T @ J for J in net.jacobian(X, theta))
    for gram in (kron_gram, _kron_gram_numpy):
        S = np.full((net.rho, net.rho), np.nan)
        gram(args, activations(args, N, work), jt, np.full(gram_work_size(args, N), np.nan), S)
        np.testing.assert_allclose(S, expected, rtol=0, atol=1e-13 * np.abs(expected).max())
        assert np.array_equal(S, S.T)


def _symmetric_cases(rng: np.random.Generator):
    for rho in (1, 2, 3, 6, 28, SMALL, SMALL + 7):
        A = rng.normal(size=(rho, rho))
        yield f"indefinite {rho}", A + A.T
        J = rng.normal(size=(max(rho // 3, 1), rho))
        yield f"rank-deficient PSD {rho}", J.T @ J
        yield f"graded {rho}", np.diag(10.0 ** rng.uniform(-8, 8, rho)) + 1e-3 * (A + A.T)
    B = rng.normal(size=(8, 8))
    # entries whose squares leave the floating-point range: a column-norm underflow once
    # turned a Householder vector infinite (a hypothesis case of test_gain: Γ⁻¹ = I + 1e-156·…)
    yield "tiny off-diagonal", np.eye(8) + 1e-156 * (B + B.T)
    yield "tiny", 1e-170 * (B + B.T)
    yield "huge", 1e160 * (B + B.T)
    yield "identity", np.eye(9)
    yield "zero", np.zeros((5, 5))
    yield (
        "already tridiagonal",
        np.diag(np.arange(7.0)) + np.diag(np.ones(6), 1) + np.diag(np.ones(6), -1),
    )
    D = np.diag([3.0, 3.0, 3.0, -1.0, 2.0])
    Q, _ = np.linalg.qr(rng.normal(size=(5, 5)))
    yield "repeated", Q @ D @ Q.T


def test_the_compiled_monitors_read_eigvalsh():
    """The monitors' eigenvalues, compiled (numba's eigvalsh: LAPACK's dsyevd): λmin and the
    rank of the stack's ΣΦ′ᵀΦ′ (laws/excitation.fe_monitor) and λ(Γ)'s range from Γ⁻¹
    (laws/gain.spectrum_range) within 20·ρ·eps·‖A‖ of numpy's, on graded, rank-deficient,
    tiny, huge and repeated spectra; A left unchanged."""
    from lbcl_mj.laws.excitation import fe_monitor, numerical_rank
    from lbcl_mj.laws.gain import spectrum_range

    rng = np.random.default_rng(8)
    for name, A in _symmetric_cases(rng):
        A = np.ascontiguousarray(A)
        kept = A.copy()
        expected = np.linalg.eigvalsh(A)
        tol = 20 * len(A) * np.finfo(float).eps * max(np.abs(expected).max(), 1e-300)
        lam, rank = fe_monitor(A, 1e-10)
        assert abs(lam - expected[0]) <= tol, name
        assert rank == numerical_rank(expected, 1e-10), name
        if expected[0] > 1e3 * tol:  # a positive definite Γ⁻¹
            lo, hi = spectrum_range(A, np.zeros(3))
            np.testing.assert_allclose([1 / hi, 1 / lo], expected[[0, -1]], rtol=1e-12)
        assert np.array_equal(A, kept), name

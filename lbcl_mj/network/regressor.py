"""The informed anchor: f's own structure, linear in its parameters — what a model-based user
has instead of a DNN.

    Φ(X, θ) = Y(X) θ,   Y(X) ∈ R^{n×ρ} fixed, θ the plant's parameters.

- On an arm, f = −M(q)⁻¹ (C q̇ + g + D q̇ + K (q − q_s) + F_c tanh(q̇ / v_s)) and the bracket is
  linear in [π; D; K; F_c] (π: the 10 inertial parameters per body), so with the arm's known
  M(q) — the input map already uses it — Y(X) = −M(q)⁻¹ [W(q, q̇, 0) | diag(q̇) | diag(q − q_s)
  | diag(tanh(q̇/v_s))] with W Pinocchio's joint-torque regressor (the spring and Coulomb
  columns when the model has them; the structure, v_s included, is taken as known, the values
  not). The true parameters make Φ = f exactly (:func:`true_parameters`).
- On the paper's plant, each drift's own basis: f1 = [a + b; b − a sin x1] with
  a = sin(x1 + x2) cos(ẋ1 − ẋ2), b = cos x1 sin x2 cos ẋ1 sin ẋ2 → per output {a, b, a sin x1}
  (ρ = 6); f2 = [x1 ẋ2 tanh x2 + sech² x1; sech²(ẋ1 + ẋ2) − sech² x2] → per output
  {x1 ẋ2 tanh x2, sech² x1, sech²(ẋ1 + ẋ2), sech² x2} (ρ = 8).

Each column is scaled to unit RMS over Ω (a fixed diagonal change of variables θ = D θ_phys,
Y = Y_phys D⁻¹, D the columns' RMS over uniform points of Ω; a column that is zero there keeps
scale 1): the physical columns differ by orders of magnitude (a link's mass against its
rotational inertia, through M(q)⁻¹), and at the paper's gains the adaptation on the raw
columns is unstable at the 10 ms step — with unit columns the features have the scale of the
DNN's and its gains mean the same. :func:`true_parameters` returns D θ_phys.

Y does not depend on θ, so the stack stores each sample's Y (``stack.reevaluate`` off for this
model: exact, since Y(X_i) never changes) and the law's residual is the linearized one, which
is exact here. The features are Python (Pinocchio); the compiled kernel reaches them through
``network/kernel.py``'s feature callback, once per control step at the current state.
"""

from __future__ import annotations

import itertools

import numpy as np
import pinocchio as pin
from scipy.linalg.lapack import dposv

from lbcl_mj.errors import ConfigError
from lbcl_mj.network.dnn import Shapes
from lbcl_mj.network.kernel import FEATURES, REGRESSOR_ID

Array = np.ndarray
_keys = itertools.count(1)


def _paper_f1(X: Array) -> Array:
    x1, x2, v1, v2 = X.T
    a = np.sin(x1 + x2) * np.cos(v1 - v2)
    b = np.cos(x1) * np.sin(x2) * np.cos(v1) * np.sin(v2)
    return np.stack([a, b, a * np.sin(x1)], axis=1)


def _paper_f2(X: Array) -> Array:
    x1, x2, v1, v2 = X.T
    sech2 = lambda y: 1.0 - np.tanh(y) ** 2  # noqa: E731
    return np.stack([x1 * v2 * np.tanh(x2), sech2(x1), sech2(v1 + v2), sech2(x2)], axis=1)


PAPER_BASES = {"f1": _paper_f1, "f2": _paper_f2}
PAPER_TRUE = {  # the drifts' own coefficients in their bases, per output (module docstring)
    "f1": np.array([1.0, 1.0, 0.0, 0.0, 1.0, -1.0]),
    "f2": np.array([1.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, -1.0]),
}


class Regressor(Shapes):
    """Φ(X, θ) = Y(X) θ of a known structure (module docstring): the interface of
    :class:`~lbcl_mj.network.DNN` that runs, scoring and reports use."""

    linear = True  # Φ′ does not depend on θ: θ̂(0) = 0, the stack stores Y
    stored = True  # the stack keeps each sample's Y (re-evaluating it would call Python)
    act_id = REGRESSOR_ID

    def __init__(
        self, features, n_in: int, n_out: int, rho: int, name: str, omega=None, point=None
    ) -> None:
        self._raw, self._point, self.name = features, point, name
        self.n_in, self.n_out, self.rho = int(n_in), int(n_out), int(rho)
        self.column_scale = np.ones(self.rho)  # D: the columns' RMS over Ω
        if omega is not None:
            Y = self._raw(np.asarray(omega, dtype=float))
            rms = np.sqrt(np.mean(Y * Y, axis=(0, 1)))
            self.column_scale = np.where(rms > 1e-12 * max(rms.max(), 1e-300), rms, 1.0)
        self._inverse_scale = 1.0 / self.column_scale
        self.out_scale = np.ones(self.n_out)
        self.widths = ()
        self.shapes = ((self.rho, 1),)
        self._one = np.empty((1, self.n_out, self.rho))  # the one point's Y, reused
        self.key = next(_keys)
        FEATURES[self.key] = self

    def __repr__(self) -> str:
        return f"Regressor({self.name}, n_in={self.n_in}, n_out={self.n_out}, rho={self.rho})"

    def layer_slices(self) -> list[slice]:
        return [slice(0, self.rho)]

    def kernel_args(self, raw: bool = False) -> tuple[Array, ...]:
        """The DNN's six kernel arrays, reused: rows = [key of the feature callback],
        cols = [n], offsets = [0, ρ], the rest unused."""
        rows = np.array([self.key], dtype=np.int64)
        cols = np.array([self.n_out], dtype=np.int64)
        offs = np.array([0, self.rho], dtype=np.int64)
        return rows, cols, offs, np.zeros(1), np.zeros(1), self.out_scale.copy()

    def features(self, X: Array) -> Array:
        """Y(X) (N, n, ρ)."""
        return self._scaled(self._check_x(X))

    def _scaled(self, X: Array) -> Array:
        """Y(X) = Y_phys(X) D⁻¹ for X of the right shape (the one place the columns scale)."""
        Y = self._raw(X)
        Y *= self._inverse_scale
        return Y

    def evaluate_into(self, X: Array, theta: Array, want_jac: bool, phi: Array, jt: Array) -> None:
        """The kernel's callback: Φ into ``phi`` (N, n), Y transposed into ``jt`` (ρ, n, N);
        one point (the loop's every step) through ``point``, the same arithmetic without
        the batch's allocations."""
        if self._point is not None and len(X) == 1:
            Y = self._point(X[0], self._one)  # C order, as the batch's: the same matmul
            Y *= self._inverse_scale
        else:
            Y = self._scaled(X)  # the kernel's own arrays: shapes known, no check
        np.matmul(Y, theta, out=phi)
        if want_jac:
            jt[:, :, :] = Y.transpose(2, 1, 0)

    def forward(self, X: Array, theta: Array) -> Array:
        return self.features(X) @ np.asarray(theta, dtype=float)

    def jacobian(self, X: Array, theta: Array) -> Array:
        return self.features(X)

    def forward_jacobian(self, X: Array, theta: Array) -> tuple[Array, Array]:
        Y = self.features(X)
        return Y @ np.asarray(theta, dtype=float), Y


def paper_regressor(drift: str, omega=None) -> Regressor:
    """The paper drift's own basis, one block per output (module docstring)."""
    if drift not in PAPER_BASES:
        raise ConfigError(f"the regressor comparator has no basis for drift {drift!r}")
    basis = PAPER_BASES[drift]

    def features(X: Array) -> Array:
        B = basis(X)
        m = B.shape[1]
        Y = np.zeros((len(X), 2, 2 * m))
        Y[:, 0, :m], Y[:, 1, m:] = B, B
        return Y

    return Regressor(features, 4, 2, PAPER_TRUE[drift].size, f"paper {drift}", omega)


class _ArmColumns:
    """[W(q, q̇, 0) | diag(q̇) | diag(q − q_s) | diag(tanh(q̇/v_s))] (n, P) at one state, into
    one buffer, reused: the features are called once per control step from the compiled loop,
    where numpy's per-call overheads (np.diag, np.hstack, np.triu) were most of their cost."""

    def __init__(self, truth) -> None:
        n = truth.n
        self.model, self.data, self.zero = truth.model, truth.data, np.zeros(n)
        self.spring = truth.spring_origin if np.any(truth.stiffness) else None
        self.v_s = (
            None
            if truth.friction is None
            else np.broadcast_to(np.asarray(truth.friction.v_s, float), (n,)).copy()
        )
        W = pin.computeJointTorqueRegressor(self.model, self.data, self.zero, self.zero, self.zero)
        self.n_w = np.asarray(W).reshape(n, -1).shape[1]
        blocks = 1 + (self.spring is not None) + (self.v_s is not None)
        self.cols = np.zeros((n, self.n_w + blocks * n))

    def __call__(self, q: Array, v: Array) -> Array:
        n, cols, k = len(q), self.cols, self.n_w
        W = pin.computeJointTorqueRegressor(self.model, self.data, q, v, self.zero)
        cols[:, :k] = np.asarray(W).reshape(n, -1)  # one joint: a vector
        # the diagonal blocks element by element: n is small, and a scalar store is cheaper
        # than numpy's fancy indexing (most of this call's cost when it was used)
        for i in range(n):
            cols[i, k + i] = v[i]
        if self.spring is not None:
            k += n
            for i in range(n):
                cols[i, k + i] = q[i] - self.spring[i]
        if self.v_s is not None:
            k += n
            level = np.tanh(v / self.v_s)  # numpy's tanh, not math's: they differ in the last bit
            for i in range(n):
                cols[i, k + i] = level[i]
        return cols


def arm_regressor(truth, omega=None) -> Regressor:
    """−M(q)⁻¹ × the arm's torque regressor (module docstring); M from Pinocchio's CRBA with
    the model's armature, as MuJoCo's (its upper triangle, which LAPACK's Cholesky solve
    ``dposv`` reads)."""
    n, columns = truth.n, _ArmColumns(truth)
    model, data = truth.model, truth.data

    def point(x: Array, out: Array) -> Array:
        """Y_phys at one state into ``out`` (1, n, P); ``out``."""
        q, v = x[:n], x[n:]
        M, C = pin.crba(model, data, q), columns(q, v)  # M's upper triangle; C the bracket
        _, Y, info = dposv(M, C, lower=0)  # (copies C: the buffer stays as it was)
        if info != 0:  # not positive definite in floating point: the general solve
            Y = np.linalg.solve(np.triu(M) + np.triu(M, 1).T, C)
        np.negative(Y, out=out[0])
        return out

    def features(X: Array) -> Array:
        out = np.empty((len(X), n, columns.cols.shape[1]))
        for i, x in enumerate(X):
            point(x, out[i : i + 1])
        return out

    return Regressor(features, 2 * n, n, columns.cols.shape[1], "rigid body", omega, point)


def true_parameters(truth, net: Regressor | None = None) -> Array:
    """θ with Y(X)θ = f(X): the arm's inertial parameters, damping, springs and Coulomb levels
    (or the paper drift's coefficients) — scaled by ``net``'s column scales D when given."""
    scale = 1.0 if net is None else net.column_scale
    if hasattr(truth, "name") and truth.name in PAPER_TRUE:
        return PAPER_TRUE[truth.name] * scale
    m = truth.model
    parts = [np.concatenate([m.inertias[i].toDynamicParameters() for i in range(1, m.njoints)])]
    parts.append(truth.damping)
    if np.any(truth.stiffness):
        parts.append(truth.stiffness)
    if truth.friction is not None:
        parts.append(np.asarray(truth.friction.F_c, dtype=float))
    return np.concatenate(parts) * scale


def regressor_for(truth, omega=None) -> Regressor:
    """The informed anchor of a plant's truth: the arm's rigid-body regressor, or the paper
    drift's basis, its columns scaled over the points ``omega`` of Ω; a truth with neither is
    refused."""
    if hasattr(truth, "model") and hasattr(truth, "damping"):
        return arm_regressor(truth, omega)
    if getattr(truth, "name", None) in PAPER_BASES:
        return paper_regressor(truth.name, omega)
    raise ConfigError(
        "the regressor comparator needs a rigid-body arm or the paper's f1/f2: this plant's "
        "truth has no known structure"
    )

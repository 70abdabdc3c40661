"""The feedforward DNN Φ(X, θ) of eq. (GeneralDNN) and its Jacobian Φ′ = ∂Φ/∂θ.

Layout (docs/decisions.md, "Symbols and layout"): v_j ∈ R^{L_j × L_{j+1}} with
L_0 = n_in + 1 and L_j = w_j + 1 for the hidden layers (the +1 is the bias augmentation
X_a = [X; 1], φ_j(y) = [σ(y); 1]);
L_{k+1} = n_out. θ = [vec(v_0); …; vec(v_k)] with the paper's column-major vec, so the
entry v_j[r, c] sits at offset_j + r + c·L_j.

Everything is batched over the first axis: one call evaluates the current state and all N
history-stack points.

Fixed input and output scaling (no parameters, so Φ(X, 0) = 0 still holds and the theory is
unchanged): Φ(X, θ) = s_out ⊙ Φ̃((X − c) ⊙ s_in, θ), with Φ̃ the network above; its Jacobian is
s_out ⊙ Φ̃′. The defaults c = 0, s_in = s_out = 1 change nothing (bit for bit). A scenario sets
them to map its state box Ω to [−1, 1] and its f to order 1 (``network.input_scaling``,
``network.output_scaling``). The Jacobian uses the block formulas after eq. (Phij_DNN),
Φ′_j = (∏_{l=j+1..k} v_lᵀ φ′_l)(I_{L_{j+1}} ⊗ φ_jᵀ), accumulated back to front.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from lbcl_mj.errors import ConfigError
from lbcl_mj.network import kernel
from lbcl_mj.network.activations import get_activation

BACKENDS = ("auto", "numba", "numpy")

Array = np.ndarray


class Shapes:
    """The argument checks every model of Φ shares (the DNN, network/rbf.py,
    network/regressor.py): θ of length ρ, X of shape (N, n_in)."""

    rho: int
    n_in: int

    def _check_theta(self, theta: Array) -> Array:
        theta = np.asarray(theta, dtype=float)
        if theta.shape != (self.rho,):
            raise ConfigError(f"θ must have shape ({self.rho},) for {self!r}, got {theta.shape}")
        return theta

    def _check_x(self, X: Array) -> Array:
        X = np.asarray(X, dtype=float)
        if X.ndim != 2 or X.shape[1] != self.n_in:
            raise ConfigError(f"X must have shape (N, {self.n_in}), got {X.shape}")
        return X


class DNN(Shapes):
    """Fully connected DNN with bias augmentation; θ is one flat column-major vector.

    Args:
        n_in: input dimension m (2n for X = [x; ẋ]).
        widths: hidden-layer widths w_1..w_k (may be empty: Φ = v_0ᵀ X_a).
        n_out: output dimension n.
        activation: "tanh", "sigmoid" or "swish".
        backend: "numba" (the compiled kernel, also what the control step runs), "numpy"
            (the independent reference path), or "auto" (numba unless LBCL_MJ_NO_JIT=1).
    """

    def __init__(
        self,
        n_in: int,
        widths: Sequence[int],
        n_out: int,
        activation: str = "tanh",
        backend: str = "auto",
        input_center: Sequence[float] | None = None,
        input_halfwidth: Sequence[float] | None = None,
        output_scale: Sequence[float] | None = None,
    ) -> None:
        if backend not in BACKENDS:
            raise ConfigError(f"DNN: backend must be one of {BACKENDS}, got {backend!r}")
        if backend == "numba" and not kernel.available():
            raise ConfigError("DNN: backend 'numba' asked for, but LBCL_MJ_NO_JIT=1 is set")
        self.backend = "numba" if backend == "auto" and kernel.available() else backend
        if self.backend == "auto":
            self.backend = "numpy"
        for name, value in (("n_in", n_in), ("n_out", n_out)):
            if not isinstance(value, int | np.integer) or value < 1:
                raise ConfigError(f"DNN: {name} must be a positive integer, got {value!r}")
        widths = list(widths)
        if any(not isinstance(w, int | np.integer) or w < 1 for w in widths):
            raise ConfigError(f"DNN: widths must be positive integers, got {widths!r}")
        self.n_in = int(n_in)
        self.n_out = int(n_out)
        self.widths = tuple(int(w) for w in widths)
        self.activation = get_activation(activation)
        rows = [self.n_in + 1] + [w + 1 for w in self.widths]  # L_0 .. L_k
        cols = [*self.widths, self.n_out]  # L_1 .. L_{k+1}
        self.shapes: tuple[tuple[int, int], ...] = tuple(zip(rows, cols, strict=True))
        sizes = [r * c for r, c in self.shapes]
        self.offsets: tuple[int, ...] = tuple(int(o) for o in np.cumsum([0, *sizes]))
        self.rho = self.offsets[-1]
        self._rows = np.array([r for r, _ in self.shapes], dtype=np.int64)
        self._cols = np.array([c for _, c in self.shapes], dtype=np.int64)
        self._offs = np.array(self.offsets, dtype=np.int64)
        self.act_id = kernel.ACT_IDS[self.activation.name]
        self.in_center = self._vector(input_center, self.n_in, 0.0, "input_center")
        halfwidth = self._vector(input_halfwidth, self.n_in, 1.0, "input_halfwidth")
        self.out_scale = self._vector(output_scale, self.n_out, 1.0, "output_scale")
        if np.any(halfwidth <= 0) or np.any(self.out_scale <= 0):
            raise ConfigError("DNN: input_halfwidth and output_scale must be > 0")
        self.in_scale = 1.0 / halfwidth

    @staticmethod
    def _vector(value, size: int, default: float, name: str) -> Array:
        out = np.full(size, default) if value is None else np.asarray(value, dtype=float)
        if out.shape != (size,) or not np.all(np.isfinite(out)):
            raise ConfigError(f"DNN: {name} must hold {size} finite numbers, got {value!r}")
        return out

    def kernel_args(self, raw: bool = False) -> tuple[Array, ...]:
        """The layout and scaling arrays the compiled kernel takes after X and θ; ``raw``
        without the output scale (the kernel then returns Φ̃ and Φ̃′)."""
        out = np.ones(self.n_out) if raw else self.out_scale
        return self._rows, self._cols, self._offs, self.in_center, self.in_scale, out

    def __repr__(self) -> str:
        return (
            f"DNN(n_in={self.n_in}, widths={list(self.widths)}, n_out={self.n_out}, "
            f"activation={self.activation.name!r}, rho={self.rho}, backend={self.backend!r})"
        )

    # -- parameter layout ---------------------------------------------------------------
    def layer_slices(self) -> list[slice]:
        """Slices of θ holding vec(v_0), …, vec(v_k)."""
        return [slice(a, b) for a, b in zip(self.offsets[:-1], self.offsets[1:], strict=True)]

    def unflatten(self, theta: Array) -> list[Array]:
        """Split θ into the matrices v_j (column-major vec, see module docstring)."""
        theta = self._check_theta(theta)
        return [
            theta[s].reshape(c, r).T
            for s, (r, c) in zip(self.layer_slices(), self.shapes, strict=True)
        ]

    def flatten(self, layers: Sequence[Array]) -> Array:
        """Inverse of :meth:`unflatten`: θ = [vec(v_0); …; vec(v_k)]."""
        return np.concatenate([np.asarray(v, dtype=float).T.ravel() for v in layers])

    # -- evaluation ------------------------------------------------------------------------
    def forward(self, X: Array, theta: Array) -> Array:
        """Φ(X, θ) for X of shape (N, n_in); returns (N, n_out)."""
        X = self._check_x(X)
        if self.backend == "numba":
            return self._kernel(X, self._check_theta(theta), False)[0]
        return self._layers_forward(X, self.unflatten(theta))[0][-1] * self.out_scale

    def jacobian(self, X: Array, theta: Array) -> Array:
        """Φ′(X, θ) = ∂Φ/∂θ for X of shape (N, n_in); returns (N, n_out, ρ)."""
        return self.forward_jacobian(X, theta)[1]

    def forward_jacobian(self, X: Array, theta: Array) -> tuple[Array, Array]:
        """Φ and Φ′ in one pass: shapes (N, n_out) and (N, n_out, ρ)."""
        if self.backend == "numba":
            return self._kernel(self._check_x(X), self._check_theta(theta), True)
        v = self.unflatten(theta)
        ys, acts = self._layers_forward(self._check_x(X), v)
        return ys[-1] * self.out_scale, self._backward(ys, acts, v)

    def _layers_forward(self, X: Array, v: list[Array]) -> tuple[list[Array], list[Array]]:
        """Pre-activations Φ_j (eq. Phij_DNN) and augmented inputs φ_j of every layer."""
        ones = np.ones((X.shape[0], 1))
        a = np.hstack([(X - self.in_center) * self.in_scale, ones])  # X_a, scaled
        ys, acts = [], []
        for j, vj in enumerate(v):
            if j > 0:
                a = np.hstack([self.activation.f(ys[-1]), ones])  # φ_j = [σ(Φ_{j-1}); 1]
            acts.append(a)
            ys.append(a @ vj)
        return ys, acts

    def _backward(self, ys: list[Array], acts: list[Array], v: list[Array]) -> Array:
        """Φ′ blocks, back to front: B_j = ∂Φ/∂Φ_j, Φ′_j = B_j (I ⊗ φ_jᵀ)."""
        N = acts[0].shape[0]
        J = np.empty((N, self.n_out, self.rho))
        B = np.broadcast_to(np.diag(self.out_scale), (N, self.n_out, self.n_out))
        for j in range(len(v) - 1, -1, -1):
            a = acts[j]
            block = B[:, :, :, None] * a[:, None, None, :]  # (N, n, L_{j+1}, L_j)
            J[:, :, self.offsets[j] : self.offsets[j + 1]] = block.reshape(N, self.n_out, -1)
            if j > 0:  # through v_jᵀ φ′_j; the bias row of v_j has zero derivative
                B = (B @ v[j][:-1].T) * self.activation.df(ys[j - 1])[:, None, :]
        return J

    def _kernel(self, X: Array, theta: Array, want_jac: bool) -> tuple[Array, Array]:
        X = np.ascontiguousarray(X)
        theta = np.ascontiguousarray(theta)
        return kernel.forward_jacobian_kernel(X, theta, self.kernel_args(), self.act_id, want_jac)

"""A Gaussian radial-basis-function network: the linear-in-parameters comparator of the DNN.

    Φ(X, θ) = Wᵀ ψ(X),   ψ_m(X) = exp(−‖(X − c_m) ⊘ h‖² / (2σ²)),   m = 1 … M,

with W ∈ R^{M×n} the weights, θ = vec(W) column-major (as the DNN's layers: θ[o·M + m] =
W[m, o]), so Φ′(X) = I_n ⊗ ψ(X)ᵀ does not depend on θ and ΣΦ′ᵢᵀΦ′ᵢ = I_n ⊗ Σψᵢψᵢᵀ: the FE
condition of a linear model, exact. No bias feature: f̂ ≡ 0 at θ = 0.

The features are fixed over Ω by one rule (:func:`rbf_for`): M = ρ_DNN / n centres — the same
number of weights as the scenario's DNN — placed by k-means (scipy's ``kmeans2``, k-means++
start, a fixed generator) on 4 000 uniform points of Ω in coordinates scaled by Ω's half-widths
h, and one width σ for all, the mean distance from a centre to its nearest other centre (in
the same scaled coordinates), so neighbouring Gaussians overlap at e^{−1/2}.

The compiled kernel (network/kernel.py) evaluates it through the DNN's own entry point —
:meth:`RBF.kernel_args` packs the centres and scales into arrays of the same types as the
DNN's, and :data:`RBF_ID` in the activation slot selects its branch — so one compile of the
control step serves both models.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from scipy.cluster.vq import kmeans2

from lbcl_mj.errors import ConfigError
from lbcl_mj.network.dnn import Shapes
from lbcl_mj.network.kernel import RBF_ID, available, forward_jacobian_kernel

Array = np.ndarray
RBF_POINTS = 4000  # uniform points of Ω the centres are fitted to
RBF_STREAM = 7  # the stream of offtraj_points they come from (sim/setup.py)
RBF_SEED = 20250  # the k-means generator's seed: the features are the scenario's, not a run's


class RBF(Shapes):
    """Φ(X, θ) = Wᵀψ(X) (module docstring); the interface of :class:`~lbcl_mj.network.DNN`
    that runs, scoring and reports use."""

    linear = True  # Φ′ does not depend on θ: θ̂(0) = 0, no symmetry to align
    act_id = RBF_ID

    def __init__(
        self,
        centres: Array,
        halfwidth: Sequence[float],
        sigma: float,
        n_out: int,
        output_scale: Sequence[float] | None = None,
    ) -> None:
        c = np.ascontiguousarray(centres, dtype=float)
        h = np.asarray(halfwidth, dtype=float)
        if c.ndim != 2 or c.shape[0] < 1 or h.shape != (c.shape[1],) or np.any(h <= 0):
            raise ConfigError(f"RBF: centres (M, n_in) and n_in half-widths > 0, got {c.shape}")
        if not (np.isfinite(sigma) and sigma > 0) or n_out < 1:
            raise ConfigError(f"RBF: σ must be > 0 and n_out ≥ 1, got {sigma!r}, {n_out!r}")
        self.centres, self.halfwidth, self.sigma = c, h, float(sigma)
        self.M, self.n_in, self.n_out = c.shape[0], c.shape[1], int(n_out)
        self.rho = self.M * self.n_out
        out = np.ones(self.n_out) if output_scale is None else np.asarray(output_scale, float)
        if out.shape != (self.n_out,) or np.any(out <= 0):
            raise ConfigError(f"RBF: output_scale must hold {self.n_out} numbers > 0")
        self.out_scale = out
        self.widths = ()  # no hidden layers (reports that print the architecture)
        self.shapes = ((self.M, self.n_out),)

    def __repr__(self) -> str:
        return f"RBF(M={self.M}, n_in={self.n_in}, n_out={self.n_out}, σ={self.sigma:.3g})"

    def layer_slices(self) -> list[slice]:
        return [slice(0, self.rho)]

    def kernel_args(self, raw: bool = False) -> tuple[Array, ...]:
        """The DNN's six kernel arrays, reused: rows = [M], cols = [n], offsets = [0, ρ],
        center = the centres row by row (M·n_in), scale = [1/h; 1/(2σ²)], out_scale."""
        rows = np.array([self.M], dtype=np.int64)
        cols = np.array([self.n_out], dtype=np.int64)
        offs = np.array([0, self.rho], dtype=np.int64)
        scale = np.append(1.0 / self.halfwidth, 0.5 / self.sigma**2)
        out = np.ones(self.n_out) if raw else self.out_scale
        return rows, cols, offs, self.centres.ravel().copy(), scale, out

    def features(self, X: Array) -> Array:
        """ψ(X) (N, M): the NumPy reference of the kernel's features."""
        X = self._check_x(X)
        d = (X[:, None, :] - self.centres[None, :, :]) / self.halfwidth
        return np.exp(-np.sum(d * d, axis=2) / (2.0 * self.sigma**2))

    def forward(self, X: Array, theta: Array) -> Array:
        """Φ(X, θ) (N, n_out)."""
        return self.forward_jacobian(X, theta, want_jac=False)[0]

    def jacobian(self, X: Array, theta: Array) -> Array:
        """Φ′(X) (N, n_out, ρ): I_n ⊗ ψ(X)ᵀ, scaled by the output scale."""
        return self.forward_jacobian(X, theta)[1]

    def forward_jacobian(
        self, X: Array, theta: Array, want_jac: bool = True
    ) -> tuple[Array, Array]:
        X, theta = self._check_x(X), self._check_theta(theta)
        if available():
            args = self.kernel_args()
            return forward_jacobian_kernel(
                np.ascontiguousarray(X), np.ascontiguousarray(theta), args, RBF_ID, want_jac
            )
        return self.reference(X, theta, want_jac)

    def reference(self, X: Array, theta: Array, want_jac: bool = True) -> tuple[Array, Array]:
        """Φ and Φ′ by NumPy from :meth:`features` (the kernel's independent reference)."""
        psi = self.features(X)
        W = theta.reshape(self.n_out, self.M).T  # column-major vec
        phi = (psi @ W) * self.out_scale
        J = np.zeros((len(X), self.n_out, self.rho if want_jac else 0))
        if want_jac:
            for o in range(self.n_out):
                J[:, o, o * self.M : (o + 1) * self.M] = psi * self.out_scale[o]
        return phi, J


def rbf_centres(points: Array, halfwidth: Array, M: int) -> tuple[Array, float]:
    """The rule of the module docstring on ``points`` of Ω: (centres (M, n_in), σ)."""
    scaled = points / halfwidth
    rng = np.random.default_rng(RBF_SEED)
    centres, _ = kmeans2(scaled, M, iter=50, minit="++", seed=rng)
    if M > 1:
        d = np.linalg.norm(centres[:, None, :] - centres[None, :, :], axis=2)
        np.fill_diagonal(d, np.inf)
        sigma = float(np.mean(d.min(axis=1)))
    else:
        sigma = 1.0
    return centres * halfwidth, sigma


def rbf_for(points: Array, lo: Array, hi: Array, rho: int, n_out: int, output_scale=None) -> RBF:
    """The comparator with ``rho`` weights (M = ρ / n centres) for Ω = [lo, hi], its centres
    fitted to ``points`` of Ω (module docstring)."""
    M = max(1, rho // n_out)
    h = 0.5 * (np.asarray(hi, float) - np.asarray(lo, float))
    centres, sigma = rbf_centres(points, h, M)
    return RBF(centres, h, sigma, n_out, output_scale)

"""The stack's information matrix and its excitation (Assumption FE_Controls, Lemma 1 (iii)).

S = Σ_i Φ′ᵀ(X_i, θ̂)Φ′(X_i, θ̂): the term the LS gain adds (eq. AdaptiveGamma), the matrix whose
λmin the FE assumption bounds below by λ_e, and whose rank is the rank of
[Φ′ᵀ(X_1, θ̂), …, Φ′ᵀ(X_N, θ̂)] of Lemma 1 (iii). The rank is counted from S's eigenvalues w as
#{w_j > rtol · max(w_max, 0)} (``metrics.rank_rtol``, default 1e-10, i.e. singular values above
1e-5 σ_max — S squares the singular values, so a tolerance much below √eps ≈ 1e-8 would count
round-off). The control step monitors both; the maxmin stack policy ranks by them.
"""

from __future__ import annotations

import numpy as np

from lbcl_mj._blas import gram_update
from lbcl_mj._jit import jit

Array = np.ndarray


@jit
def stacked(jac_i: Array) -> Array:
    """Jt (ρ, n·N), column o·N + i = Φ′_o(X_i)ᵀ — the stack's layout in the step (what the
    kernel's ``forward_jacobian_into`` writes) — from Φ′ᵢ in the (N, n, ρ) layout."""
    N, n, rho = jac_i.shape
    return np.ascontiguousarray(jac_i.transpose((2, 1, 0))).reshape((rho, n * N))


@jit
def information(Jt: Array, S: Array) -> None:
    """S ← Σ_i Φ′ᵀ(X_i, θ̂)Φ′(X_i, θ̂) = Jt Jtᵀ as one symmetric rank-k update (ρ × ρ), in
    place; Jt (ρ, n·N) holds the stack's Φ′ᵢᵀ side by side (:func:`stacked`)."""
    gram_update(Jt, S, 1.0, 0.0)


@jit
def information_and_sum(G: Array, S_ext: Array, S: Array, g: Array) -> None:
    """S ← Σ_i Φ′ᵢᵀΦ′ᵢ = Jt Jtᵀ and g ← Σ_i Φ′ᵢᵀ εᵢ = Jt ε from one symmetric rank-k update of
    G = [Jt; εᵀ] ((ρ + 1), n·N; ε in Jt's column order): its (ρ + 1) × (ρ + 1) result
    ``S_ext`` holds S as its leading block and g as its last column — one pass over Jt for
    both products the laws take of the stack (eqs. AdaptiveGamma, Implementable_Update)."""
    rho = S.shape[0]
    gram_update(G, S_ext, 1.0, 0.0)
    S[:, :] = S_ext[:rho, :rho]
    g[:] = S_ext[:rho, rho]


@jit
def stack_information(jac_i: Array) -> Array:
    """S = Σ_i Φ′ᵀ(X_i, θ̂)Φ′(X_i, θ̂) (ρ × ρ) for ``jac_i`` (N, n, ρ)."""
    rho = jac_i.shape[2]
    S = np.zeros((rho, rho))
    information(stacked(jac_i), S)
    return S


@jit
def numerical_rank(w: Array, rtol: float) -> int:
    """Number of eigenvalues of a PSD matrix above rtol·λmax (w sorted ascending)."""
    if len(w) == 0 or not w[-1] > 0.0:
        return 0
    return int(np.sum(w > rtol * w[-1]))


@jit
def fe_monitor(S: Array, rtol: float):
    """(λmin(S), rank of the stack by Lemma 1 (iii)) for S = Σ_i Φ′ᵢᵀΦ′ᵢ."""
    w = np.linalg.eigvalsh(S)
    return w[0], numerical_rank(w, rtol)

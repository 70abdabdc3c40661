"""Finite-excitation monitor of the history stack (Assumption FE_Controls, Lemma 1).

Along a run, at every monitor step, the stack's information matrix S = Σ_i Φ′ᵀ(X_i, θ̂)Φ′(X_i, θ̂)
gives two numbers:
- λmin(S), compared with λ_e (``metrics.lambda_e``): the FE assumption asks λmin(S) ≥ λ_e for
  all t after some T > t_Δ; the run reports the first time it holds (``fe_time``) and the
  fraction of monitor samples after it that keep it (``fe_hold_fraction``).
- the rank test of Lemma 1 (iii): rank [Φ′ᵀ(X_1, θ̂), …, Φ′ᵀ(X_N, θ̂)] = ρ. That matrix's rank
  is the rank of S; it is counted from S's eigenvalues w as #{w_j > rtol · max(w_max, 0)}
  (``metrics.rank_rtol``, default 1e-10, i.e. singular values above 1e-5 σ_max — S squares
  the singular values, so a tolerance much below √eps ≈ 1e-8 would count round-off).
"""

from __future__ import annotations

import numpy as np

from lbcl_mj._jit import jit

Array = np.ndarray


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


def fe_metrics(
    t: Array, lam: Array, rank: Array, lambda_e: float, rho: int, has_stack: bool = True
) -> dict:
    """First times λmin ≥ λ_e and rank = ρ, and how the stack's excitation ends up; every
    stack figure None (not applicable) for a law without a stack term (the baseline)."""
    if not has_stack:
        keys = (
            "fe_time",
            "fe_hold_fraction",
            "stack_lambda_min_max",
            "stack_lambda_min_final",
            "stack_rank_max",
            "full_rank_time",
        )
        return {"fe_lambda_e": float(lambda_e), **dict.fromkeys(keys), "rho": int(rho)}
    known = np.isfinite(lam)
    ok = known & (lam >= lambda_e)
    full = np.isfinite(rank) & (rank >= rho)
    first = int(np.argmax(ok)) if ok.any() else None
    return {
        "fe_lambda_e": float(lambda_e),
        "fe_time": None if first is None else float(t[first]),
        "fe_hold_fraction": None if first is None else float(np.mean(ok[first:][known[first:]])),
        "stack_lambda_min_max": float(np.max(lam[known])) if known.any() else None,
        "stack_lambda_min_final": float(lam[known][-1]) if known.any() else None,
        "stack_rank_max": int(np.nanmax(rank)) if np.isfinite(rank).any() else 0,
        "full_rank_time": float(t[np.argmax(full)]) if full.any() else None,
        "rho": int(rho),
    }

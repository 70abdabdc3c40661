"""Finite-excitation monitor of the history stack (Assumption FE_Controls, Lemma 1).

Along a run, at every monitor step, the stack's information matrix S = Σ_i Φ′ᵀ(X_i, θ̂)Φ′(X_i, θ̂)
gives two numbers:
- λmin(S), compared with λ_e (``metrics.lambda_e``): the FE assumption asks λmin(S) ≥ λ_e for
  all t after some T > t_Δ; the run reports the first time it holds (``fe_time``) and the
  fraction of monitor samples after it that keep it (``fe_hold_fraction``).
- the rank test of Lemma 1 (iii): rank [Φ′ᵀ(X_1, θ̂), …, Φ′ᵀ(X_N, θ̂)] = ρ, the rank of S.

Both are monitored inside the control step (``laws/excitation.py``, their one home); here the
recorded series become the run's FE metrics.
"""

from __future__ import annotations

import numpy as np

Array = np.ndarray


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

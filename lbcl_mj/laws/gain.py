"""Least-squares adaptation gain Γ with forgetting and eigenvalue bounds (eq. AdaptiveGamma).

    d/dt Γ⁻¹ = −β Γ⁻¹ + γ1 Σ_i Φ′ᵀ(X_i, θ̂) Φ′(X_i, θ̂)   while λ_Γ,min < λ(Γ) < λ_Γ,max,
    d/dt Γ⁻¹ = 0                                            otherwise.

Decision (discrete time, D4): Γ⁻¹ is stepped by explicit Euler and the step is *accepted only
if every eigenvalue of the resulting Γ stays strictly inside (λ_Γ,min, λ_Γ,max)*; otherwise Γ⁻¹
is held. This is the paper's switch evaluated on the candidate, so Γ never crosses its bounds.

The state is Γ⁻¹ and its Cholesky factor L (L Lᵀ = Γ⁻¹, lower): Γ itself is never formed.
The laws apply Γ to a vector by two triangular solves (:func:`apply_gain`, 2ρ² flops — what
a product with a stored Γ costs), and each accepted step factorises the new Γ⁻¹ in place
(ρ³/3 flops; a general inverse costs 2ρ³ and a Woodbury update, for a thin stack,
O(Nρ² + N²ρ)). Cost per step, with S = Σ_i Φ′ᵢᵀΦ′ᵢ formed by the caller as a rank-k update:
- *Bounds, certified cheaply.* The state carries lo ≤ λmin(Γ⁻¹) and hi ≥ λmax(Γ⁻¹). With
  c = 1 − β dt and S ⪰ 0, Weyl's inequality gives λmin(cand) ≥ c·lo and
  λmax(cand) ≤ c·hi + γ1 dt tr(S): when that interval is inside the bounds (with a 1e-9
  relative margin for round-off) the step is accepted with no eigenvalues computed, and
  written into Γ⁻¹ in place. Otherwise each side the certificate leaves open is decided
  exactly by a Cholesky factorisation: λmax(cand) < 1/λ_Γ,min ⟺ I/λ_Γ,min − cand ≻ 0, and
  λmin(cand) > 1/λ_Γ,max ⟺ cand − I/λ_Γ,max ≻ 0 (ρ³/3 flops each, where an eigen-decomposition
  costs several times that). The same decision as the
  candidate's eigenvalues in exact arithmetic; in floating point both are backward stable to
  ≈ ρ·eps·‖cand‖ (a test holds the decisions to eigvalsh's).
- *Slack.* A side decided at its threshold would keep the threshold as its bound, and the
  certificate, whose increment γ1 dt tr(S) can outgrow the forgetting's β dt·hi, would then
  fail at every later step although the spectrum may be far inside (the paper's f1 run:
  λmax(Γ⁻¹) ≈ 4 700 under a ceiling of 10⁴, an exact test per step). So the side is first
  tested at a threshold just beyond an estimate of the extreme eigenvalue — a few power
  iterations (:data:`POWER_STEPS`) with the candidate for λmax, with Γ through the previous
  factor for λmin (a Rayleigh quotient, so on the inner side of the truth), widened by
  :data:`SLACK` — when that is inside the bound: passing it proves the bound holds and leaves
  the tested threshold as the new, tighter bound; failing it (rare: the estimate was poor)
  falls back to the test at the bound itself. The decision is the bound's either way; only
  how often the certificate suffices changes. Only a Γ that sits at a bound pays the tests.
- While only forgetting acts (before t_Δ, or γ1 = 0): Γ⁻¹ ← c Γ⁻¹ and L ← √c L.
Everything is exact algebra; only round-off differs from inverting Γ⁻¹ (tested).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from lbcl_mj._blas import cholesky_lower, cholesky_solve
from lbcl_mj._jit import jit

Array = np.ndarray
MARGIN = 1e-9  # relative safety margin of the certified bound test
POWER_STEPS = 2  # power iterations per estimate of an extreme eigenvalue (the slack) …
POWER_STEPS_FIRST = 8  # … and from 1_ρ/√ρ, the first time
SLACK = 0.25  # relative: the slack-making test's threshold beyond that estimate


@dataclass(frozen=True)
class GainState:
    """Γ⁻¹, its Cholesky factor (lower; L Lᵀ = Γ⁻¹) and bounds = (lo, hi, exact) on the
    spectrum of Γ⁻¹ (exact = 1: eigenvalues)."""

    Gamma_inv: Array
    chol: Array
    bounds: Array
    power: Array | None = None  # (2, ρ): the bound tests' power vectors (gain_update)

    @property
    def Gamma(self) -> Array:  # noqa: N802  (the paper's symbol)
        """Γ = (Γ⁻¹)⁻¹, formed for inspection (the laws never form it)."""
        return apply_gain(self.chol, np.eye(len(self.chol)))


def initial_gain(rho: int, gamma0: float) -> GainState:
    """Γ(0) = γ0·I_ρ."""
    eye = np.eye(rho)
    return GainState(eye / gamma0, eye / math.sqrt(gamma0), np.array([1 / gamma0, 1 / gamma0, 1.0]))


def apply_gain(chol: Array, x: Array) -> Array:
    """Γ x for Γ⁻¹ = L Lᵀ (x a vector, or a matrix column by column)."""
    x = np.asarray(x, dtype=float)
    if x.ndim == 1:
        return gain_times(chol, x)
    return np.column_stack([gain_times(chol, np.ascontiguousarray(c)) for c in x.T])


@jit
def gain_times(chol: Array, x: Array) -> Array:
    """Γ x = L⁻ᵀ L⁻¹ x (two triangular solves)."""
    out = np.empty_like(x)
    cholesky_solve(chol, x, out)
    return out


def eig_range(state: GainState) -> tuple[float, float]:
    """(λmin(Γ), λmax(Γ)), for monitoring (an eigen-decomposition unless known exactly)."""
    lo, hi = spectrum_range(state.Gamma_inv, state.bounds)
    return float(lo), float(hi)


@jit
def spectrum_range(Gamma_inv: Array, bounds: Array):
    """(λmin(Γ), λmax(Γ)) from exact bounds on Γ⁻¹'s spectrum, else from Γ⁻¹'s eigenvalues."""
    if bounds[2]:
        return 1.0 / bounds[1], 1.0 / bounds[0]
    w = np.linalg.eigvalsh(Gamma_inv)
    return 1.0 / w[-1], 1.0 / w[0]


@jit
def gain_inverse_rate(Gamma_inv: Array, S: Array, beta: float, gamma1: float) -> Array:
    """Active branch of eq. (AdaptiveGamma); S = Σ_i Φ′ᵢᵀΦ′ᵢ (arrays, or one entry of each)."""
    return -beta * Gamma_inv + gamma1 * S


@jit
def _inside(lo: float, hi: float, lam_min: float, lam_max: float) -> bool:
    """λ(Γ) ∈ (λ_min, λ_max) ⟺ λ(Γ⁻¹) ∈ (1/λ_max, 1/λ_min)."""
    return lo > 1.0 / lam_max and hi < 1.0 / lam_min


@jit
def _euler(Gamma_inv: Array, S: Array, beta: float, gamma1: float, dt: float, out: Array) -> None:
    """out ← Γ⁻¹ + dt·(−β Γ⁻¹ + γ1 S), the Euler step of eq. AdaptiveGamma, entry by entry
    (``out`` may be Γ⁻¹: no temporary ρ × ρ array)."""
    rho = Gamma_inv.shape[0]
    for a in range(rho):
        for b in range(rho):
            g = Gamma_inv[a, b]
            out[a, b] = g + dt * gain_inverse_rate(g, S[a, b], beta, gamma1)


@jit
def _definite(A: Array, shift: float, sign: float, scratch: Array) -> bool:
    """sign·(A − shift·I) ≻ 0, by whether its Cholesky factorisation (of A's lower triangle,
    into ``scratch``'s) succeeds: λmin(A) > shift for sign = +1, λmax(A) < shift for sign = −1;
    with shift = 0, sign = +1 it is A's own factor (Γ⁻¹'s, exactly as copied)."""
    rho = A.shape[0]
    for a in range(rho):
        for b in range(a):
            scratch[a, b] = sign * A[a, b]
        scratch[a, a] = sign * (A[a, a] - shift)
    return cholesky_lower(scratch) == 0


@jit
def _extreme_estimate(cand: Array, chol: Array, top: bool, v: Array, w: Array) -> float:
    """A Rayleigh quotient of ``cand`` after :data:`POWER_STEPS` power iterations of cand
    (≤ λmax(cand), ``top``) or of Γ = (L Lᵀ)⁻¹ through the previous factor ``chol``
    (≥ λmin(cand)), from ``v`` — the last such estimate's vector, kept from step to step (Γ⁻¹
    changes little per step, so two iterations follow its extreme eigenvector), or 1_ρ/√ρ the
    first time (:data:`POWER_STEPS_FIRST` iterations then) — which it leaves there; ``w``:
    scratch."""
    rho, steps = cand.shape[0], POWER_STEPS
    if not np.dot(v, v) > 0.0:
        v[:] = 1.0 / math.sqrt(rho)
        steps = POWER_STEPS_FIRST
    for _ in range(steps):
        if top:
            _times(cand, v, w)
        else:
            cholesky_solve(chol, v, w)
        norm = math.sqrt(np.dot(w, w))
        if not norm > 0.0:
            break
        for a in range(rho):
            v[a] = w[a] / norm
    _times(cand, v, w)
    return np.dot(v, w)


@jit
def _times(A: Array, v: Array, out: Array) -> None:
    """out ← A v for a symmetric A, as Σ_b v_b A[b] (rows added: it vectorises; no temporary)."""
    out[:] = 0.0
    for b in range(A.shape[0]):
        vb, row = v[b], A[b]
        for a in range(A.shape[0]):
            out[a] += vb * row[a]


@jit
def _side_holds(cand, chol, bound, top, scratch, v) -> float:
    """Whether λmax(cand) < bound (``top``) or λmin(cand) > bound: the bound a passed test
    proves — a threshold with slack when the estimate allows one — or NaN if it fails; ``v``
    the side's power-iteration vector (:func:`_extreme_estimate`)."""
    sign = -1.0 if top else 1.0
    est = _extreme_estimate(cand, chol, top, v, scratch[0])
    slack = est * (1.0 + SLACK) if top else est / (1.0 + SLACK)
    inside = slack < bound if top else slack > bound
    if inside and _definite(cand, slack, sign, scratch):
        return slack
    return bound if _definite(cand, bound, sign, scratch) else math.nan


@jit
def gain_update(
    Gamma_inv, chol, bounds, S, beta, gamma1, dt, lam_min, lam_max, work, scratch, vectors
):
    """One step of Γ⁻¹ in place (see the module docstring): Γ⁻¹, its factor and the bounds
    change only if the step is accepted; returns whether it was. S (ρ, ρ) = Σ_i Φ′ᵢᵀΦ′ᵢ, or
    no stack term when γ1 = 0 or S has no rows; ``work``, ``scratch``: (ρ, ρ) arrays;
    ``vectors`` (2, ρ): the slack estimates' power vectors (top, bottom), kept by the caller
    from step to step (zeros: none yet)."""
    c = 1.0 - beta * dt
    lo, hi, exact = bounds[0], bounds[1], bounds[2]
    if gamma1 == 0.0 or S.shape[0] == 0:  # forgetting only: exact closed form
        if _inside(lo * c, hi * c, lam_min, lam_max):
            new = (lo * c, hi * c, exact)
        else:
            if exact:
                return False
            w = np.linalg.eigvalsh(Gamma_inv * c)
            if not _inside(w[0], w[-1], lam_min, lam_max):
                return False
            new = (w[0], w[-1], 1.0)
        if c != 1.0:  # β = 0: nothing changes
            Gamma_inv *= c
            chol *= math.sqrt(c)
        bounds[0], bounds[1], bounds[2] = new
        return True
    cert_lo = c * lo * (1.0 - MARGIN)
    cert_hi = (c * hi + gamma1 * dt * np.trace(S)) * (1.0 + MARGIN)
    if _inside(cert_lo, cert_hi, lam_min, lam_max):
        _euler(Gamma_inv, S, beta, gamma1, dt, Gamma_inv)
        bounds[0], bounds[1], bounds[2] = cert_lo, cert_hi, 0.0
    else:
        _euler(Gamma_inv, S, beta, gamma1, dt, work)
        floor, ceiling = 1.0 / lam_max, 1.0 / lam_min  # the bounds on Γ⁻¹'s spectrum
        if cert_lo <= floor:
            cert_lo = _side_holds(work, chol, floor, False, scratch, vectors[1])
            if math.isnan(cert_lo):
                return False
        if cert_hi >= ceiling:
            cert_hi = _side_holds(work, chol, ceiling, True, scratch, vectors[0])
            if math.isnan(cert_hi):
                return False
        Gamma_inv[:, :] = work
        bounds[0], bounds[1], bounds[2] = cert_lo, cert_hi, 0.0
    if not _definite(Gamma_inv, 0.0, 1.0, chol):  # ≻ 0 by the bounds: never fails in practice
        raise FloatingPointError("gain: Γ⁻¹ inside its bounds failed to factorise")
    return True


def step_gain(
    state: GainState,
    S: Array | None,
    beta: float,
    gamma1: float,
    dt: float,
    lam_min: float,
    lam_max: float,
) -> GainState:
    """One step of eq. (AdaptiveGamma) on a :class:`GainState` (``S = None``: no stack term);
    the same state object back when the step is held."""
    rho = len(state.Gamma_inv)
    S = np.zeros((0, 0)) if S is None else np.ascontiguousarray(S, dtype=float)
    G_inv, chol, bounds = state.Gamma_inv.copy(), state.chol.copy(), state.bounds.copy()
    power = np.zeros((2, rho)) if state.power is None else state.power.copy()
    work, scratch = np.empty((rho, rho)), np.empty((rho, rho))
    accepted = gain_update(
        G_inv, chol, bounds, S, beta, gamma1, dt, lam_min, lam_max, work, scratch, power
    )
    return GainState(G_inv, chol, bounds, power) if accepted else state

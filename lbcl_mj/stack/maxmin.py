"""The "maxmin" history-stack policy: keep the samples that excite (``stack.policy``).

The paper's stack is a sliding window (``"window"``, stack/history.py): it forgets the rest of the
trajectory every ``window`` samples. ``"maxmin"`` keeps a fixed set of ``window`` samples and,
at every refresh, offers it each new sample: the sample enters only if swapping it for one
stored sample makes S = Σ_i Φ′ᵀ(X_i, θ̂)Φ′(X_i, θ̂) better excited, in the sense of Chowdhary
& Johnson's singular-value-maximising selection, and replaces the stored sample whose removal
hurts least. Until the set is full every sample enters (as in the window).

"Better excited" is *leximin* on S's spectrum: eigenvalues at or below ``rank_rtol``·λmax are
numerically zero and count as 0 (the FE monitor's rank test, identify/fe.py); the sorted
spectra are compared from the smallest up, and the first that differs decides. While S is
full rank that is λmin itself; while it is rank-deficient (λmin ≡ 0, the usual case on a
closed curve) a swap that raises the rank wins, and λmin never drops at an admission.

Cost per refresh (with θ̂ the current one, decision D5): Φ′ at the stored and the new samples;
per new sample, one eigen-decomposition of S for the first-order screening — a new sample
with no more energy ‖Φ′ V_w‖² in S's weakest eigen-directions V_w (the numerical null space
and the smallest eigenvalue above it) than the weakest stored sample is refused there; the
removals that hurt least are the stored samples with the least such energy — then, for the
:data:`TRIES` best of them, S's rank-n up/downdate and one exact eigenvalue check of the swap.
No search over every candidate × stored-sample pair.
"""

from __future__ import annotations

import numpy as np

from lbcl_mj._jit import entry, jit
from lbcl_mj.laws.excitation import stack_information
from lbcl_mj.network.kernel import forward_jacobian_kernel
from lbcl_mj.stack.history import COUNT, DUE, N_SNAP, NEXT, Stack
from lbcl_mj.stack.layout import sample_x

Array = np.ndarray
TRIES = 3  # removals checked exactly per offered sample (ties in the screening are common)
NEW_DIRECTION = 1e150  # score of a sample that adds a direction to a rank-deficient stack


@jit
def _zero_floor(lam: Array, rtol: float) -> float:
    """Eigenvalues at or below this are numerically zero: rtol·λmax (the FE rank test's)."""
    return rtol * max(lam[-1], 0.0)


@jit
def _clip(lam: Array, rtol: float) -> Array:
    return np.where(lam > _zero_floor(lam, rtol), lam, 0.0)


@jit
def leximin_spectrum(S: Array, rtol: float) -> Array:
    """S's eigenvalues ascending, those ≤ rtol·λmax set to 0 (numerically zero)."""
    return _clip(np.linalg.eigvalsh(S), rtol)


@jit
def leximin_better(a: Array, b: Array) -> bool:
    """Whether spectrum ``a`` is strictly better than ``b``: at the first index where they
    differ, ``a`` is larger (both ascending, as :func:`leximin_spectrum` returns them)."""
    for j in range(a.shape[0]):
        if a[j] != b[j]:
            return a[j] > b[j]
    return False


@jit
def weak_energy(S: Array, J: Array, rtol: float):
    """(S's leximin spectrum, its numerical null space V_0, its weakest direction v above it,
    every stored sample's energy ‖Φ′ᵢ v‖² — stored samples have none in V_0)."""
    lam, V = np.linalg.eigh(S)
    spectrum = _clip(lam, rtol)
    zero = min(int(np.sum(spectrum == 0.0)), lam.shape[0] - 1)
    V0 = np.ascontiguousarray(V[:, :zero])
    v = np.ascontiguousarray(V[:, zero : zero + 1])
    N, n, rho = J.shape
    energy = np.sum((J.reshape(N * n, rho) @ v).reshape(N, n) ** 2, axis=1)
    return spectrum, V0, v, energy


@jit
def promising(Jc: Array, V0: Array, v: Array, energy: Array, floor: float) -> float:
    """How promising a new sample Φ′ = ``Jc`` is, to first order: with energy in the null space
    V_0 above ``floor`` it adds a direction (:data:`NEW_DIRECTION` + that energy, above any
    other score); else its energy along v beyond the weakest stored sample's (≤ 0: it cannot
    help)."""
    null = np.sum((Jc @ V0) ** 2) if V0.shape[1] else 0.0
    if null > floor:
        return NEW_DIRECTION + null
    return np.sum((Jc @ v) ** 2) - np.min(energy)


@jit
def _swap(S: Array, J: Array, Jc: Array, rtol: float, spectrum: Array, energy: Array) -> int:
    """The first of the :data:`TRIES` removals that hurt least (least weak energy) whose swap
    for ``Jc`` makes S's leximin spectrum better; applied to ``S``, ``J`` in place. −1: none."""
    gain = Jc.T @ Jc
    for r in np.argsort(energy)[:TRIES]:
        candidate = S + gain - J[r].T @ J[r]  # rank-n up- and downdate
        if leximin_better(leximin_spectrum(candidate, rtol), spectrum):
            S[:, :] = candidate
            J[r] = Jc
            return r
    return -1


@jit
def offer(S: Array, J: Array, Jc: Array, rtol: float) -> tuple[int, int]:
    """Offer new samples with Φ′ = ``Jc`` (M, n, ρ) to the full set with Φ′ᵢ = ``J`` (N, n, ρ)
    and information ``S``: the most promising of them (:func:`promising`) is tried, the
    others are near duplicates of it. Returns (the index it replaced, or −1 when no swap
    improves S or none can help to first order; which of ``Jc`` was tried). ``S`` and ``J``
    change in place on a swap."""
    spectrum, V0, v, energy = weak_energy(S, J, rtol)
    floor = _zero_floor(spectrum, rtol)
    scores = np.empty(Jc.shape[0])
    for i in range(Jc.shape[0]):
        scores[i] = promising(np.ascontiguousarray(Jc[i]), V0, v, energy, floor)
    best = int(np.argmax(scores))
    if scores[best] <= 0.0:
        return -1, best
    return _swap(S, J, np.ascontiguousarray(Jc[best]), rtol, spectrum, energy), best


@entry
def maxmin_refresh(
    stack: Stack, fresh: int, theta: Array, net, act: int, n: int, rtol: float
) -> int:
    """The maxmin policy's refresh: the last ``fresh`` samples of the window fill the set
    while it has room; once it is full, they are offered (:func:`offer`, Φ′ at the current
    θ̂) — consecutive samples, 10 ms apart, are near duplicates, so one offer per refresh.
    Returns the index replaced, or −1. The loop calls it when the step has marked it due
    (``counters[DUE]``), and it clears the mark."""
    ring, snap, c = stack.ring, stack.snap, stack.counters
    c[DUE] = 0
    W = ring.shape[0]
    fresh = min(fresh, c[COUNT])
    first = (c[NEXT] - fresh) % W
    N, j = c[N_SNAP], 0
    while j < fresh and N < W:  # filling: every sample enters
        snap[N] = ring[(first + j) % W]
        N, j = N + 1, j + 1
    c[N_SNAP] = N
    if j == fresh:
        return -1
    rows = ring[(first + np.arange(j, fresh)) % W]
    J = forward_jacobian_kernel(sample_x(snap, n), theta, net, act, True)[1]
    Jc = forward_jacobian_kernel(sample_x(rows, n), theta, net, act, True)[1]
    out, which = offer(stack_information(J), J, Jc, rtol)
    if out >= 0:
        snap[out] = rows[which]
    return out

"""Where f is learned: function errors binned by the distance of a test point from the data.

One mean over the box Ω mixes generalisation with extrapolation: a test point next to the
states a run visited asks what the network learned there, one far from them asks what it
guesses. Here every run is scored on a dense test set, each point binned by its distance to
the states the run visited, in the coordinates (X − c_Ω) ⊘ h_Ω where Ω maps to [−1, 1] (the
network's own input coordinates under ``network.input_scaling = "box"``): a distance of 0.1
is a tenth of the box's half-width. Bands (``metrics.band_edges``, default 0.1, 0.3, 0.6):
≤ 0.1, 0.1–0.3, 0.3–0.6, > 0.6.

The test set: ``metrics.band_points`` uniform points of Ω and ``metrics.band_near_points``
points near the visited set (a visited state moved by a random direction times a radius
uniform in [0, :data:`NEAR_REACH`] half-widths, kept inside Ω), so the near bands hold enough
points in any dimension; drawn from their own seed (``metrics.offtraj_seed`` +
:data:`STREAM`), independent of the run's.
The paper's X_OT stays the off-trajectory set of Tables I and II (D6).

Per band: the number of points, the mean ‖f − Φ(·, θ)‖ and what f̂ ≡ 0 scores there (mean
‖f‖). The same bands score the oracles, and the function-space distance to them,
mean ‖Φ(·, θ̂) − Φ(·, θ*)‖ — the identification measure, where weight distances are blind to
the network's symmetries (``network/symmetry.py``).
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np
from scipy.spatial import cKDTree

from lbcl_mj.scenario.fit import box

Array = np.ndarray
NEAR_REACH = 0.3  # the near points lie within this distance of a visited state [half-widths]
STREAM = 7  # the test set's seed is metrics.offtraj_seed + STREAM
LEAF = 128  # points per leaf of the k-d tree of the visited states (distances)


@dataclass(frozen=True, kw_only=True)
class BandSet:
    """A run's banded test set."""

    X: Array  # (P, 2n) test points in Ω
    f: Array  # (P, n) the truth there
    band: Array  # (P,) band index of each point: 0 nearest … len(edges) farthest
    distance: Array  # (P,) distance to the visited states, in half-widths of Ω
    edges: tuple[float, ...]
    uniform: int  # the first ``uniform`` points are uniform in Ω, the rest near the data


def labels(edges: tuple[float, ...]) -> list[str]:
    """ "≤ 0.1", "0.1–0.3", …, "> 0.6" for edges (0.1, 0.3, 0.6)."""
    out = [f"≤ {edges[0]:g}"]
    out += [f"{a:g}–{b:g}" for a, b in itertools.pairwise(edges)]
    return [*out, f"> {edges[-1]:g}"]


def distances(points: Array, visited: Array, center: Array, halfwidth: Array) -> Array:
    """min_k ‖(x − X_k) ⊘ h‖ for every point x: (P,) from points (P, m), visited (K, m) — by a
    k-d tree of the visited states (exact nearest neighbours: ≈ 20 × faster than all P × K
    distances at 3 000 × 10 000, and free of their expansion's cancellation); states that are
    not finite are no states (inf when none is). The tree split at the middle of each cell
    (``balanced_tree=False``) with cells that keep their box (``compact_nodes=False``) and
    :data:`LEAF` points a leaf: a run's states lie along a curve, and so
    split the query of Ω's points is several times faster than scipy's defaults, with the
    same distances to the bit."""
    b = (visited - center) / halfwidth
    b = b[np.all(np.isfinite(b), axis=1)]
    if not len(b):
        return np.full(len(points), np.inf)
    tree = cKDTree(b, leafsize=LEAF, balanced_tree=False, compact_nodes=False)
    return tree.query((points - center) / halfwidth, k=1)[0]


def band_set(
    visited: Array,
    lo: Array,
    hi: Array,
    truth,
    *,
    uniform: int,
    near: int,
    edges: tuple[float, ...],
    seed: int,
) -> BandSet:
    """The test set of a run that visited ``visited`` (K, 2n) in Ω = [lo, hi]."""
    rng = np.random.default_rng(seed + STREAM)
    center, half = 0.5 * (lo + hi), 0.5 * (hi - lo)
    box = rng.uniform(lo, hi, size=(uniform, len(lo)))
    seeds = visited[rng.integers(0, len(visited), size=near)] if len(visited) else box[:0]
    way = rng.normal(size=seeds.shape)
    way /= np.maximum(np.linalg.norm(way, axis=1, keepdims=True), 1e-300)
    reach = rng.uniform(0.0, NEAR_REACH, size=(len(seeds), 1))
    close = np.clip(seeds + reach * way * half, lo, hi)
    X = np.vstack([box, close])
    d = distances(X, visited, center, half) if len(visited) else np.full(len(X), np.inf)
    band = np.searchsorted(np.asarray(edges), d, side="left")
    return BandSet(X=X, f=truth(X), band=band, distance=d, edges=tuple(edges), uniform=uniform)


def band_means(bands: BandSet, values: Array) -> list[float]:
    """The mean of per-point ``values`` (P,) over each band (NaN for an empty band)."""
    out = []
    for i in range(len(bands.edges) + 1):
        sel = bands.band == i
        out.append(float(values[sel].mean()) if sel.any() else float("nan"))
    return out


def omega_mean(bands: BandSet, values: Array) -> float:
    """The mean of per-point ``values`` over the uniform points of Ω (NaN when there are none)."""
    return float(values[: bands.uniform].mean()) if bands.uniform else float("nan")


def band_metrics(bands: BandSet, phi: Array, prefix: str = "f_band") -> dict[str, float]:
    """Per band i: ``{prefix}{i}`` mean ‖f − Φ‖, ``{prefix}{i}_zero`` f̂ ≡ 0's (mean ‖f‖) and
    ``{prefix}{i}_count``; ``{prefix}_omega`` the mean over the uniform points of Ω."""
    err = np.linalg.norm(bands.f - phi, axis=1)
    zero = np.linalg.norm(bands.f, axis=1)
    out: dict[str, float] = {}
    for i, (e, z) in enumerate(zip(band_means(bands, err), band_means(bands, zero), strict=True)):
        out[f"{prefix}{i}"], out[f"{prefix}{i}_zero"] = e, z
        out[f"{prefix}{i}_count"] = int(np.sum(bands.band == i))
    out[f"{prefix}_omega"] = omega_mean(bands, err)
    return out


def coverage(bands: BandSet) -> dict[str, float]:
    """``coverage{i}``: the fraction of Ω (of its uniform test points) within ``edges[i]`` of
    the visited states — how much of the box the run's data came near."""
    near = bands.distance[: bands.uniform]
    return {f"coverage{i}": float(np.mean(near <= e)) for i, e in enumerate(bands.edges)}


def function_distance(bands: BandSet, phi: Array, phi_ref: Array) -> tuple[list[float], float]:
    """Mean ‖Φ(·, θ̂) − Φ(·, θ*)‖ — the distance between the two functions — per band, and over
    the uniform points of Ω."""
    gap = np.linalg.norm(phi - phi_ref, axis=1)
    return band_means(bands, gap), omega_mean(bands, gap)


def bands_of(setup, series: dict[str, Array]) -> BandSet:
    """The banded test set of a run: its visited (true, finite) states, the scenario's Ω and
    ``metrics.band_*`` settings, its truth."""
    sc, n = setup.scenario, setup.net.n_out
    m = sc.metrics
    lo, hi = box(sc, 2 * n)
    visited = np.hstack([series["q"], series["qd"]])
    visited = visited[np.all(np.isfinite(visited), axis=1)]
    return band_set(
        visited,
        lo,
        hi,
        setup.final_truth,  # f at the end of the run (after a payload change: the loaded arm's)
        uniform=m.band_points,
        near=m.band_near_points,
        edges=tuple(m.band_edges),
        seed=m.offtraj_seed,
    )

"""Statistics over seeds: median and interquartile range, paired improvements, bootstrap
intervals of the median.

The bootstrap resamples seeds with replacement (:data:`BOOTSTRAP` resamples, percentile
interval of the median) from a generator the caller passes, so the same results give the same
intervals. The improvement of a law in a seed is 1 − metric(law)/metric(baseline) with the
same θ̂(0) (``metrics.improvement``).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from lbcl_mj.laws import BASELINE
from lbcl_mj.scoring.metrics import improvement

BOOTSTRAP = 2000  # resamples


@dataclass(frozen=True)
class Stat:
    """Median and interquartile range over seeds (one seed: all three equal)."""

    median: float
    q25: float
    q75: float
    n: int

    @staticmethod
    def of(values: list[float]) -> Stat:
        a = np.asarray(values, dtype=float)
        if not len(a) or np.all(np.isnan(a)):
            return Stat(float("nan"), float("nan"), float("nan"), len(a))
        q25, med, q75 = np.nanpercentile(a, [25, 50, 75])
        return Stat(float(med), float(q25), float(q75), len(a))

    def to_dict(self) -> dict[str, float]:
        return {"median": self.median, "q25": self.q25, "q75": self.q75, "n": self.n}


def law_stats(
    runs: dict[str, list[dict[str, Any]]], metric: str, baseline: str = BASELINE
) -> dict[str, tuple[Stat, Stat | None]]:
    """Per law: (Stat of ``metric`` over seeds, Stat of the paired improvement over baseline).

    ``runs[law]`` lists one metrics dict per seed, in the same seed order for every law.
    """
    base = [m[metric] for m in runs[baseline]]
    out = {}
    for law, ms in runs.items():
        vals = [m[metric] for m in ms]
        imp = None
        if law != baseline:
            imp = Stat.of([improvement(v, b) for v, b in zip(vals, base, strict=True)])
        out[law] = (Stat.of(vals), imp)
    return out


def bootstrap_ci(values: np.ndarray, rng: np.random.Generator) -> tuple[float, float]:
    """Percentile 95 % interval of the median over resampled seeds."""
    v = np.asarray(values, dtype=float)
    v = v[np.isfinite(v)]
    if len(v) < 2:
        return (float("nan"), float("nan"))
    meds = np.median(rng.choice(v, size=(BOOTSTRAP, len(v)), replace=True), axis=1)
    lo, hi = np.percentile(meds, [2.5, 97.5])
    return float(lo), float(hi)


def describe(values: list[float], rng: np.random.Generator) -> dict[str, float]:
    """n, median, IQR and the bootstrap 95 % interval of the median; {"n": 0} when no value
    is defined (e.g. the baseline's stack)."""
    v = np.asarray(values, dtype=float)
    if not np.isfinite(v).any():
        return {"n": 0}
    q25, med, q75 = np.nanpercentile(v, [25, 50, 75])
    lo, hi = bootstrap_ci(v, rng)
    return {
        "n": len(v),
        "median": float(med),
        "q25": float(q25),
        "q75": float(q75),
        "ci95_lo": lo,
        "ci95_hi": hi,
    }


def median(values: list[float | None]) -> float:
    """The median of the values a law has (None: not applicable, left out); NaN when none."""
    vals = [v for v in values if v is not None]
    return float(np.median(vals)) if vals else float("nan")


def wilson(k: int, n: int, z: float = 1.96) -> tuple[float, float]:
    """The Wilson score 95 % interval (z = 1.96) of a proportion k/n: (lo, hi); (nan, nan) for
    n = 0. A count such as "4/10 seeds reached FE" is a proportion with this uncertainty."""
    if n <= 0:
        return float("nan"), float("nan")
    p, zz = k / n, z * z
    centre = (p + zz / (2 * n)) / (1 + zz / n)
    half = z * np.sqrt(p * (1 - p) / n + zz / (4 * n * n)) / (1 + zz / n)
    return float(max(0.0, centre - half)), float(min(1.0, centre + half))


def paired_improvement(
    values: list[float], base: list[float], rng: np.random.Generator
) -> dict[str, float]:
    """Median over seeds of the paired improvement 1 − value/base (same θ̂(0) per seed) and
    its bootstrap 95 % interval (seeds resampled, ``rng`` passed in): {median, lo, hi, n}."""
    imps = np.array([improvement(v, b) for v, b in zip(values, base, strict=True)], dtype=float)
    imps = imps[np.isfinite(imps)]
    if not len(imps):
        return {"median": float("nan"), "lo": float("nan"), "hi": float("nan"), "n": 0}
    lo, hi = bootstrap_ci(imps, rng)
    return {"median": float(np.median(imps)), "lo": lo, "hi": hi, "n": len(imps)}


NOTHING_LEARNED = 0.9  # a seed learned nothing near the data: f_band0 ≥ this × f̂ ≡ 0's


def learned_nothing(metrics: dict[str, Any]) -> bool:
    """Whether a run's f̂(T) near the data is within 10 % of f̂ ≡ 0's (or worse): it learned
    nothing there — the seeds a median hides when the outcome is bimodal in θ̂(0)."""
    value, zero = metrics.get("f_band0"), metrics.get("f_band0_zero")
    if value is None or not zero or not np.isfinite(value):
        return True
    return bool(value >= NOTHING_LEARNED * zero)


def nothing_learned(runs: list[dict[str, Any]]) -> tuple[int, int]:
    """(seeds that learned nothing near the data, seeds) of one law's runs."""
    return sum(learned_nothing(m) for m in runs), len(runs)

"""Statistics over seeds: median and interquartile range, and paired improvements."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from lbcl_mj.metrics import improvement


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
    runs: dict[str, list[dict[str, Any]]], metric: str, baseline: str = "baseline"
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

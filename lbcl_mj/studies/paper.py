"""The paper's experiments and its printed Tables I and II — the data every study compares with.

4 experiments (f1, f2 × circular, sinusoid) × the paper's three laws; :func:`aggregate` puts
our values beside the printed ones with the improvement rows (1 − metric/baseline). With one
seed the cells are that seed's values; with K > 1 they are the median and interquartile range
over seeds, and improvements are the median of the per-seed (paired, same θ̂(0))
improvements. Rendered by ``report/tables.py``.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from lbcl_mj import shipped
from lbcl_mj.laws import BASELINE, paper_laws
from lbcl_mj.studies.stats import law_stats

PAPER_SCENARIOS = shipped.scenarios() / "paper"

TRAJECTORIES = ("circular", "sinusoid")
DRIFTS = ("f1", "f2")
LAWS = paper_laws()  # Algorithm 1, Algorithm 2, the baseline: the columns of Tables I and II
METRICS = ("rms_e", "rms_u", "rms_f", "rms_f_offtraj")  # the rows of Tables I and II
# The score of f̂ ≡ 0 for the f̃ metrics (run_metrics).
REFERENCE = {"rms_f": "rms_f_reference", "rms_f_offtraj": "offtraj_f_reference"}

# Tables I and II as printed: (trajectory, drift, law) -> metric -> value.
_PRINTED = {
    "circular": {
        "rms_e": (0.0144, 0.0144, 0.0144, 0.0144, 0.0146, 0.0146),
        "rms_u": (4.640, 4.655, 4.641, 4.656, 4.639, 4.654),
        "rms_f": (0.4121, 0.4269, 0.6860, 0.4411, 1.562, 1.453),
        "rms_f_offtraj": (0.3518, 0.3232, 0.4293, 0.3603, 1.548, 1.439),
    },
    "sinusoid": {
        "rms_e": (0.0268, 0.0268, 0.0268, 0.0268, 0.0269, 0.0269),
        "rms_u": (7.959, 7.927, 7.961, 7.928, 7.962, 7.926),
        "rms_f": (0.6210, 0.7188, 1.038, 0.6577, 1.744, 1.611),
        "rms_f_offtraj": (0.4315, 0.4878, 0.5515, 0.4496, 1.759, 1.624),
    },
}
# Printed "% Improvement over Baseline" rows: metric -> (alg1 f1, alg1 f2, alg2 f1, alg2 f2).
_PRINTED_IMPROVEMENT = {
    "circular": {
        "rms_e": (1.461, 1.273, 1.307, 1.265),
        "rms_u": (-0.0099, -0.0215, -0.0343, -0.0428),
        "rms_f": (73.62, 70.66, 56.09, 69.64),
        "rms_f_offtraj": (73.86, 74.75, 68.10, 71.85),
    },
    "sinusoid": {
        "rms_e": (0.5408, 0.4217, 0.3816, 0.4205),
        "rms_u": (0.0347, -0.0116, 0.0098, -0.0226),
        "rms_f": (64.38, 55.39, 40.46, 59.19),
        "rms_f_offtraj": (67.83, 64.69, 58.88, 67.46),
    },
}
_COLUMNS = [(law, drift) for law in LAWS for drift in DRIFTS]


def paper_value(traj: str, drift: str, law: str, metric: str) -> float:
    return _PRINTED[traj][metric][_COLUMNS.index((law, drift))]


def paper_improvement(traj: str, drift: str, law: str, metric: str) -> float:
    """Printed improvement over the baseline, as a fraction."""
    return _PRINTED_IMPROVEMENT[traj][metric][_COLUMNS.index((law, drift))] / 100.0


def scenario_file(folder: Path, traj: str, drift: str) -> Path:
    return folder / f"{drift}_{traj}.toml"


def aggregate(metrics: dict[tuple[str, str, str, int], dict[str, Any]]) -> list[dict[str, Any]]:
    """Rows (traj, drift, law, metric) with our Stat, the paired improvement Stat, and the paper."""
    seeds = sorted({k[3] for k in metrics})
    rows = []
    for traj in TRAJECTORIES:
        for drift in DRIFTS:
            for law in LAWS:
                for metric in METRICS:
                    runs = {
                        lw: [metrics[traj, drift, lw, s] for s in seeds] for lw in (law, BASELINE)
                    }
                    ours, imp = law_stats(runs, metric)[law]
                    div = sum(bool(metrics[traj, drift, law, s]["diverged"]) for s in seeds)
                    ref_key = REFERENCE.get(metric)
                    ref = (
                        float(np.median([metrics[traj, drift, law, s][ref_key] for s in seeds]))
                        if ref_key
                        else None
                    )
                    rows.append(
                        {
                            "trajectory": traj,
                            "drift": drift,
                            "law": law,
                            "metric": metric,
                            "ours": ours,
                            "improvement": imp,
                            "paper": paper_value(traj, drift, law, metric),
                            "paper_improvement": None
                            if law == BASELINE
                            else paper_improvement(traj, drift, law, metric),
                            "diverged_runs": div,
                            "reference": ref,
                            "seeds": seeds,
                        }
                    )
    return rows


def wins(metrics: dict[tuple[str, str, str, int], dict[str, Any]], law: str, metric: str):
    """Per experiment: in how many seeds ``law`` beats the baseline on ``metric``."""
    seeds = sorted({k[3] for k in metrics})
    out = {}
    for traj in TRAJECTORIES:
        for drift in DRIFTS:
            n = sum(
                metrics[traj, drift, law, s][metric] < metrics[traj, drift, BASELINE, s][metric]
                for s in seeds
            )
            out[f"{drift}_{traj}"] = (n, len(seeds))
    return out


def paper_reference(
    scenario: str, law: str, metric: str, paper: frozenset = frozenset()
) -> float | None:
    """The paper's single-seed value for an unmodified paper scenario (name
    paper_<drift>_<traj>, listed in ``paper``), else None."""
    parts = scenario.split("_")
    if scenario not in paper or len(parts) != 3 or parts[0] != "paper" or metric not in METRICS:
        return None
    return paper_value(parts[2], parts[1], law, metric)

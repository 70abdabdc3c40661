"""`lbcl-mj ablation`: from the paper as printed to the paper as its authors' code runs it,
one change at a time, and a γ3 scan — which change moves which number of Tables I and II.

**Ablation.** Row 0 is ``scenarios/paper/`` (decisions D1–D6); each later row adds one change
to the row above (cumulative), in :data:`STEPS`' order: the network depth, the plant's step,
the dither's placement — row 3, these three, is ``scenarios/paper_as_run/`` — then what the
group's code does against the printed text (θ̂(0) Xavier-normal, its constant-sign d(t)), and
last the one change no evidence supports, the dither's scale γ3.

**γ3 scan.** ``scenarios/paper_as_run/`` at each γ3 of :data:`GAMMA3`, from the dither off
(γ3 = 0: the fair comparison of the headline) up: where the paper's
pattern (a baseline worse than f̂ ≡ 0; Algorithm 1 far better) appears, and what it costs in
tracking (RMS‖e‖, RMS‖u‖ against the printed γ3).

Every cell is a median over seeds (the same θ̂(0) draw for every law within a seed) and, over
the four experiments, the range "min–max"; improvements are medians of per-seed paired
improvements. ``report/ablation.py`` writes ``ablation.md``, ``ablation.json`` (every run's
metrics) and ``ablation.csv`` (one line per row × experiment × law).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from lbcl_mj import shipped
from lbcl_mj.laws import BASELINE
from lbcl_mj.scoring.metrics import improvement
from lbcl_mj.studies.jobs import Job, Workers, collect, run_jobs
from lbcl_mj.studies.paper import DRIFTS, LAWS, TRAJECTORIES, scenario_file
from lbcl_mj.studies.stats import paired_improvement

EXPERIMENTS = tuple((d, t) for t in TRAJECTORIES for d in DRIFTS)
GAMMA3_PRINTED = 0.001
# (label, the change it adds, why)
STEPS: tuple[tuple[str, tuple[tuple[str, Any], ...], str], ...] = (
    ("paper as printed (D1–D6)", (), "scenarios/paper/"),
    ("+ four hidden layers (ρ = 34)", (("network.widths", (2, 2, 2, 2)),), "group's code"),
    ("+ plant by Euler at 10 ms", (("sim.physics_dt", 0.01),), "group's code"),
    ("+ dither inside Γ", (("dither.placement", "gamma"),), "group's code; = paper_as_run"),
    ("+ θ̂(0) Xavier-normal", (("initial.theta_init", "xavier"),), "group's code, not printed"),
    ("+ group's d(t), mean ≈ 3", (("dither.shape", "group"),), "group's code, not printed"),
    ("+ γ3 = 0.02 (20× printed)", (("gains.gamma3", 0.02),), "a fitted scale, no evidence"),
)
GAMMA3 = (0.0, 0.001, 0.003, 0.01, 0.02, 0.03, 0.05)  # the scan, dither off first [-]
METRICS = ("rms_e", "rms_u", "rms_f", "rms_f_offtraj", "rms_f_reference")


def cumulative(upto: int) -> tuple[tuple[str, Any], ...]:
    """The changes of ablation rows 1..``upto`` together."""
    return tuple(c for _, changes, _ in STEPS[1 : upto + 1] for c in changes)


def variants(scan: bool) -> list[tuple[str, str, tuple[tuple[str, Any], ...]]]:
    """(table, row label, changes to scenarios/paper/) of every row of both tables."""
    rows = [("ablation", label, cumulative(i)) for i, (label, _, _) in enumerate(STEPS)]
    if scan:
        as_run = cumulative(3)
        rows += [("gamma3", f"γ3 = {g:g}", (*as_run, ("gains.gamma3", g))) for g in GAMMA3]
    return rows


def plan(
    seeds: list[int], scan: bool, base=()
) -> tuple[list[Job], list[tuple[str, str, str, str]]]:
    """Jobs and, per job, (table, row, experiment, law); ``base``: changes of every run
    (``--set``), before each variant's own."""
    folder = shipped.scenarios() / "paper"
    jobs, keys = [], []
    for table, row, changes in variants(scan):
        for drift, traj in EXPERIMENTS:
            for seed in seeds:
                for law in LAWS:
                    jobs.append(
                        Job(
                            str(scenario_file(folder, traj, drift)),
                            law,
                            seed,
                            changes=(*base, *changes),
                        )
                    )
                    keys.append((table, row, f"{drift}_{traj}", law))
    return jobs, keys


Key = tuple[str, str, str, str]  # (table, row, experiment, law)


@dataclass(frozen=True, kw_only=True)
class Ablation:
    seeds: list[int]
    scan: bool  # with the γ3 scan
    runs: dict[Key, list[dict[str, Any]]]  # metrics per seed


def ablation(
    seeds: list[int],
    workers: Workers = None,
    scan: bool = True,
    progress=None,
    changes: Mapping[str, Any] | None = None,
) -> Ablation:
    """Run both tables; ``changes``: scenario keys set for every run (``--set``,
    ``--duration``), before each variant's own."""
    jobs, keys = plan(seeds, scan, tuple((changes or {}).items()))
    results = run_jobs(jobs, workers, progress)
    key_of = dict(zip(jobs, keys, strict=True))
    return Ablation(seeds=seeds, scan=scan, runs=collect(jobs, results, key_of.__getitem__))


def cell(runs, table: str, row: str, law: str, metric: str, paired: bool = False) -> list[float]:
    """Per experiment: the median over seeds of ``metric`` (or of its paired improvement)."""
    out = []
    for drift, traj in EXPERIMENTS:
        ms = runs[table, row, f"{drift}_{traj}", law]
        if paired:
            base = runs[table, row, f"{drift}_{traj}", BASELINE]
            vals = [improvement(m[metric], b[metric]) for m, b in zip(ms, base, strict=True)]
        else:
            vals = [m[metric] for m in ms]
        out.append(float(np.nanmedian(vals)))
    return out


def paired_cell(runs, table: str, row: str, law: str, metric: str) -> list[dict[str, float]]:
    """Per experiment: the paired improvement of ``law`` over the baseline — median over seeds
    and its bootstrap 95 % interval (studies/stats.paired_improvement, a fixed generator)."""
    out = []
    for drift, traj in EXPERIMENTS:
        ms = runs[table, row, f"{drift}_{traj}", law]
        base = runs[table, row, f"{drift}_{traj}", BASELINE]
        out.append(
            paired_improvement(
                [m[metric] for m in ms], [b[metric] for b in base], np.random.default_rng(0)
            )
        )
    return out

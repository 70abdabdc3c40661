"""The paper reproduction (``lbcl-mj reproduce``): its four experiments × the paper's three
laws × seeds, aggregated into Tables I and II (``studies/paper.py``); written by
``report/tables.py``."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from lbcl_mj.runs import environment
from lbcl_mj.studies.jobs import Job, Workers, run_jobs
from lbcl_mj.studies.paper import (
    DRIFTS,
    LAWS,
    PAPER_SCENARIOS,
    TRAJECTORIES,
    aggregate,
    scenario_file,
    wins,
)


@dataclass(frozen=True, kw_only=True)
class Reproduction:
    folder: Path  # the four experiments' scenario files
    seeds: list[int]
    metrics: dict[tuple[str, str, str, int], dict[str, Any]]  # (traj, drift, law, seed) → metrics
    series: dict[tuple[str, str, str], dict]  # (traj, drift, law) → the first seed's series
    rows: list[dict[str, Any]]  # the tables' rows (studies/paper.aggregate)
    summary: dict[str, Any]  # wins over the baseline, loop time, environment
    changes: tuple[tuple[str, Any], ...] = ()  # --set on every run: not the paper's settings


def paper_jobs(folder: Path, seeds: list[int], base=()) -> list[Job]:
    """4 experiments × 3 laws × seeds; the first seed keeps its series for the figures;
    ``base``: changes of every run (``--set``)."""
    return [
        Job(
            str(scenario_file(folder, traj, drift)),
            law,
            seed,
            keep_series=(seed == seeds[0]),
            changes=tuple(base),
        )
        for seed in seeds
        for traj in TRAJECTORIES
        for drift in DRIFTS
        for law in LAWS
    ]


def experiment(job: Job) -> tuple[str, str]:
    """(trajectory, drift) of a job, from its file name ``<drift>_<trajectory>.toml``."""
    drift, traj = Path(job.scenario).stem.split("_", 1)
    return traj, drift


def reproduce(
    seeds: list[int],
    workers: Workers = None,
    folder: Path = PAPER_SCENARIOS,
    progress=None,
    changes: Mapping[str, Any] | None = None,
) -> Reproduction:
    """Run the study and aggregate it; ``changes``: scenario keys set for every run
    (``--set``, ``--duration``) — then not the paper's settings, and the tables say so."""
    base = tuple((changes or {}).items())
    jobs = paper_jobs(Path(folder), seeds, base)
    results = run_jobs(jobs, workers, progress)
    metrics, series = {}, {}
    for job, res in zip(jobs, results, strict=True):
        metrics[(*experiment(job), job.law, job.seed)] = res["metrics"]
        if "series" in res:
            series[(*experiment(job), job.law)] = res["series"]
    summary = {
        "seeds": seeds,
        "alg1_beats_baseline_rms_f": wins(metrics, "alg1", "rms_f"),
        "alg2_beats_baseline_rms_f": wins(metrics, "alg2", "rms_f"),
        "wall_s_total": sum(m["wall_s"] for m in metrics.values()),
        "environment": environment(),
    }
    return Reproduction(
        folder=Path(folder),
        seeds=seeds,
        metrics=metrics,
        series=series,
        rows=aggregate(metrics),
        summary={**summary, "changes": dict(base)},
        changes=base,
    )

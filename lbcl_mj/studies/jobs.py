"""Many runs at once: jobs of (scenario, law, seed), run in-process or on a process pool, and
their results regrouped by any key of the job.

θ̂(0) depends only on the seed (and the network), so every law and every scenario with the
same network starts from the same draw within a seed. Results come back in job order, and
each run is deterministic, so the pool size never changes a number.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Hashable, Sequence
from dataclasses import dataclass
from typing import Any

from lbcl_mj.identify.rls import rls_variants
from lbcl_mj.runs import run, warm_up
from lbcl_mj.scenario import load_scenario
from lbcl_mj.studies.pool import map_ordered


@dataclass(frozen=True)
class Job:
    scenario: str  # path of the scenario file
    law: str
    seed: int
    keep_series: bool = False
    changes: tuple[tuple[str, Any], ...] = ()  # ("section.key", value): a variant of the file
    comparator: bool = False  # also run the rigid-body comparator on the run (identify/rls.py)

    def describe(self) -> str:
        variant = "".join(f", {k} = {v}" for k, v in self.changes)
        return f"{self.law} seed {self.seed} of {self.scenario}{variant}"


def run_job(job: Job) -> dict[str, Any]:
    """Run one job; its metrics, θ̂(T) (and series with the banded test set, and the
    comparator's scores, if asked)."""
    sc = load_scenario(job.scenario, dict(job.changes))
    result, _ = run(sc, job.law, job.seed, after=comparator_metrics if job.comparator else None)
    out: dict[str, Any] = {"job": job, "metrics": result.metrics, "theta_final": result.theta_final}
    if job.keep_series:
        out["series"], out["bands"] = result.series, result.bands
    if job.comparator:
        out["rls"] = result.extra
    return out


def comparator_metrics(setup, result) -> dict[str, dict[str, float]]:
    """The rigid-body comparator on the run's own setup (identify/rls.py), scored like a law —
    RMS ‖f − f̂‖ on / off the trajectory, whole run and second half — fed the run's measured
    state, τ and q̈ as the observer's Δ̂ ("observer") and as the exact f + u ("exact")."""
    out = rls_variants(
        setup.final_truth, result.series, setup.scenario.stack.t_delta, setup.X_ot, setup.final_f_ot
    )
    for scores in out.values():
        scores.pop("params")
    return out


def default_workers() -> int:
    return max(1, os.cpu_count() or 1)


def run_jobs(
    jobs: list[Job],
    workers: int | None = None,
    progress=None,
    then=None,
    fn=None,
    meanwhile=None,
) -> list[dict[str, Any]]:
    """Run every job on ``workers`` processes (1 = in this process); results in job order.
    Ctrl-C stops at once; a job's error is raised naming the job (studies/pool.py). ``then``:
    the follow-up jobs a result allows, appended to ``jobs``; ``fn``: what runs a job (a run,
    by default); ``meanwhile``: the caller's own work while the pool runs."""
    workers = default_workers() if workers is None else workers
    if workers > 1 and len(jobs) > 1:
        warm_up(load_scenario(jobs[0].scenario))  # compile once, here, not in every worker
    return map_ordered(fn or run_job, jobs, workers, progress, then, meanwhile)


def collect(
    jobs: Sequence[Job],
    results: Sequence[dict[str, Any]],
    key: Callable[[Job], Hashable],
    value: Callable[[dict[str, Any]], Any] = lambda r: r["metrics"],
    where: Callable[[Job, dict[str, Any]], bool] = lambda j, r: True,
) -> dict[Hashable, list[Any]]:
    """Regroup results: ``key(job)`` → the ``value`` of every result ``where`` holds, in job
    order (so per key, seeds in the order they were planned)."""
    out: dict[Hashable, list[Any]] = {}
    for job, res in zip(jobs, results, strict=True):
        if where(job, res):
            out.setdefault(key(job), []).append(value(res))
    return out

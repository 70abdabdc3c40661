"""Many runs at once: jobs of (scenario, law, seed), run in-process, on a process pool or on
a Dask cluster (:class:`Execution`), resumed from the ones a study already finished, and their
results regrouped by any key of the job.

θ̂(0) depends only on the seed (and the network), so every law and every scenario with the
same network starts from the same draw within a seed. Results come back in job order, and
each run is deterministic, so the pool size never changes a number.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Hashable, Sequence
from dataclasses import dataclass, field
from typing import Any

from lbcl_mj.identify.rls import rls_variants
from lbcl_mj.runs import run, warm_up, whole
from lbcl_mj.scenario import load_scenario
from lbcl_mj.studies.pool import imap_unordered
from lbcl_mj.studies.store import Store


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
    whole(result)  # Ctrl-C inside the loop: a partial run is no study's result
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


@dataclass(frozen=True, kw_only=True)
class Execution:
    """Where a study's jobs run, and where the finished ones are kept.

    ``workers``: processes (default: the CPU count; 1 = in this process); ``dask``: "local"
    (a LocalCluster of ``workers`` processes) or a scheduler's address (studies/cluster.py),
    ``client`` a Client already connected to it; ``store``: the folder of finished jobs
    (studies/store.py) — a job found there is not run again, every job run is kept there as
    it finishes. The executor and the store never change a number (every run is
    deterministic, and stored results are keyed by the code that made them)."""

    workers: int | None = None
    dask: str | None = None
    client: Any = None
    store: str | os.PathLike | None = None
    tally: dict[str, int] = field(default_factory=lambda: {"found": 0, "ran": 0})  # jobs so far

    @property
    def processes(self) -> int:
        return default_workers() if self.workers is None else self.workers


Workers = int | Execution | None  # what every study takes: a process count, or an Execution


def execution(workers: Workers) -> Execution:
    return workers if isinstance(workers, Execution) else Execution(workers=workers)


def warm_up_variants(jobs: Sequence[Any], quiet: bool = False) -> None:
    """Compile (or load) here, before a pool forks, every compiled variant the jobs will run —
    one control step per distinct (scenario, changes) whose stack policy is not yet loaded
    (``runs.warm_up``) — so that no worker compiles (a ``--set stack.policy=maxmin`` variant
    included). ``quiet``: a scenario that does not load is left to fail in its own job."""
    seen = set()
    for job in jobs:
        key = (job.scenario, tuple(getattr(job, "changes", ())))
        if key in seen:
            continue
        seen.add(key)
        try:
            warm_up(load_scenario(job.scenario, dict(key[1])))
        except Exception:
            if not quiet:
                raise


def run_jobs(
    jobs: Sequence[Any],
    workers: Workers = None,
    progress=None,
    then=None,
    fn=None,
    meanwhile=None,
) -> list[Any]:
    """Run every job (``fn(job)``: a run by default) as ``workers`` says (:class:`Execution`,
    or a process count); results in job order. Jobs found in the store are not run; every
    finished one is stored as it arrives. Ctrl-C stops at once; a job's error is raised
    naming the job (studies/pool.py). ``progress(done, total, job)`` as each finishes;
    ``then(i, result)``: the follow-up jobs a result allows (stored ones too), appended to
    ``jobs`` (when it is a list); ``meanwhile()``: the caller's own work while the jobs run."""
    ex, fn = execution(workers), fn or run_job
    store = Store(ex.store, fn) if ex.store is not None else None
    jobs = jobs if isinstance(jobs, list) else list(jobs)  # follow-ups are appended to it
    results: dict[int, Any] = {}

    def finish(i: int, result: Any) -> list[int]:
        """Result ``i`` in; the indices of its follow-ups that still have to run."""
        results[i] = result
        start = len(jobs)
        if then is not None:
            jobs.extend(then(i, result))
        if progress:
            progress(len(results), len(jobs), jobs[i])
        return resolve(range(start, len(jobs)))

    def resolve(indices) -> list[int]:
        """The jobs of ``indices`` not in the store (the stored ones finished here)."""
        todo = []
        for i in indices:
            found = store.read(jobs[i]) if store is not None else None
            if found is None:
                todo.append(i)
            else:
                ex.tally["found"] += 1
                todo += finish(i, found)
        return todo

    index = resolve(range(len(jobs)))  # the executor's k-th job is jobs[index[k]]
    todo = [jobs[i] for i in index]

    def arrived(k: int, result: Any) -> list:
        i = index[k]
        if store is not None:
            store.write(jobs[i], result)
        ex.tally["ran"] += 1
        new = finish(i, result)
        index.extend(new)
        return [jobs[j] for j in new]

    # a run's step compiled once, here — not in every worker (a local cluster's load the
    # cache); jobs that name no scenario compile nothing of ours
    pooled = ex.processes > 1 and len(todo) > 1
    if todo and hasattr(todo[0], "scenario") and (pooled or (ex.dask and ex.client is None)):
        warm_up_variants(todo)
    if not todo:
        if meanwhile is not None:
            meanwhile()
    elif ex.dask is not None:
        from lbcl_mj.studies.cluster import imap_dask

        if meanwhile is not None:
            meanwhile()
        for _ in imap_dask(fn, todo, ex.processes, ex.dask, ex.client, arrived):
            pass
    else:
        for _ in imap_unordered(fn, todo, ex.processes, arrived, meanwhile):
            pass
    return [results[i] for i in range(len(jobs))]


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

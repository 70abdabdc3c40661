"""Seed sweeps: every (scenario, law, seed), one result file per run, resumable.

Layout of the output folder::

    DIR/runs/<scenario name>/<law>/seed<S>.json   one per finished run (atomic write)
    DIR/summary.md, summary.csv, summary.json     the aggregate (lbcl_mj.report.aggregate)
    DIR/<scenario name>_<metric>.png              box plots per law

A run's file holds its metrics, the job, and a fingerprint of the resolved scenario. Rerunning
the same command skips every run whose file exists with the same fingerprint, so an
interrupted sweep resumes and loses nothing; a changed scenario is rerun, not mixed in.
θ̂(0) depends only on the seed, so it is shared across laws within a seed.

Executors: a local process pool (default), or dask.distributed (``--dask local`` starts a
LocalCluster of ``--workers`` single-threaded processes; ``--dask tcp://HOST:PORT`` connects to
a running scheduler, e.g. one started by dask-jobqueue on a Slurm cluster; its workers need
lbcl-mj installed and the scenario and model files at the same paths). Every run is
deterministic, so the executor never changes a number.
"""

from __future__ import annotations

import hashlib
import json
import sys
import time
from collections.abc import Callable, Iterable, Iterator
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import mujoco

from lbcl_mj.errors import ConfigError
from lbcl_mj.io import write_json
from lbcl_mj.scenario import load_scenario
from lbcl_mj.study import Job, default_workers, run_job


@dataclass(frozen=True)
class SweepJob:
    scenario: str  # scenario file
    name: str  # scenario name (folder)
    law: str
    seed: int
    fingerprint: str  # hash of the resolved scenario

    def path(self, out: Path) -> Path:
        return out / "runs" / self.name / self.law / f"seed{self.seed}.json"


def fingerprint(scenario: str | Path) -> str:
    """SHA-256 of the resolved scenario (values, not formatting) and of its model, with every
    ``<include>`` resolved (MuJoCo's flattened XML)."""
    sc = load_scenario(scenario)
    blob = json.dumps({k: v for k, v in sc.to_dict().items() if k != "source"}, sort_keys=True)
    model = mujoco.MjSpec.from_file(str(sc.model_path())).to_xml()
    return hashlib.sha256((blob + model).encode()).hexdigest()[:16]


def plan(scenarios: Iterable[str | Path], laws: list[str], seeds: list[int]) -> list[SweepJob]:
    """Every combination, seed-major so partial sweeps hold complete seeds first."""
    specs = []
    names = set()
    for path in scenarios:
        sc = load_scenario(path)
        if sc.name in names:
            raise ConfigError(f"{path}: scenario name {sc.name!r} is used twice in this sweep")
        names.add(sc.name)
        specs.append((str(path), sc.name, fingerprint(path)))
    return [SweepJob(p, n, law, s, fp) for s in seeds for p, n, fp in specs for law in laws]


def is_done(job: SweepJob, out: Path) -> bool:
    path = job.path(out)
    try:
        return json.loads(path.read_text())["fingerprint"] == job.fingerprint
    except (OSError, ValueError, KeyError):
        return False


def execute(job: SweepJob) -> dict[str, Any]:
    """Run one job (in a worker); return what its result file holds."""
    res = run_job(Job(job.scenario, job.law, job.seed))
    if res["metrics"]["interrupted"]:  # Ctrl-C inside the loop: not a finished run
        raise KeyboardInterrupt
    return {**asdict(job), "metrics": res["metrics"]}


def _pool(jobs: list[SweepJob], workers: int) -> Iterator[dict[str, Any]]:
    if workers <= 1:
        yield from map(execute, jobs)
        return
    with ProcessPoolExecutor(max_workers=workers) as pool:
        futures = [pool.submit(execute, j) for j in jobs]
        for fut in as_completed(futures):
            yield fut.result()


def _dask(jobs: list[SweepJob], workers: int, address: str) -> Iterator[dict[str, Any]]:
    from dask.distributed import Client, LocalCluster
    from dask.distributed import as_completed as dask_completed

    if address == "local":
        cluster = LocalCluster(
            n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None
        )
        client = Client(cluster)
    else:
        cluster, client = None, Client(address)
    try:
        futures = client.map(execute, jobs, pure=False)
        for fut in dask_completed(futures):
            yield fut.result()
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


class Progress:
    """A one-line progress bar with ETA on stderr."""

    def __init__(self, total: int, skipped: int, stream=sys.stderr) -> None:
        self.total, self.done, self.skipped, self.stream = total, 0, skipped, stream
        self.t0 = time.perf_counter()

    def __call__(self, job: SweepJob) -> None:
        self.done += 1
        el = time.perf_counter() - self.t0
        eta = el / self.done * (self.total - self.done)
        bar = "#" * int(30 * self.done / self.total)
        self.stream.write(
            f"\r[{bar:<30}] {self.done}/{self.total} (+{self.skipped} done before) "
            f"{_hms(el)} elapsed, ETA {_hms(eta)}  {job.name} {job.law} s{job.seed}  "
        )
        if self.done == self.total:
            self.stream.write("\n")
        self.stream.flush()


def _hms(seconds: float) -> str:
    s = round(seconds)
    return f"{s // 3600}:{s // 60 % 60:02d}:{s % 60:02d}"


def sweep(
    jobs: list[SweepJob],
    out: str | Path,
    workers: int | None = None,
    dask: str | None = None,
    progress: Callable[[int, int], Progress] | None = Progress,
) -> dict[str, int]:
    """Run the jobs not yet done, writing each result as it arrives; return counts."""
    out = Path(out)
    todo = [j for j in jobs if not is_done(j, out)]
    workers = default_workers() if workers is None else workers
    bar = progress(len(todo), len(jobs) - len(todo)) if progress and todo else None
    results = _dask(todo, workers, dask) if dask else _pool(todo, workers)
    for res in results:
        job = SweepJob(**{k: res[k] for k in ("scenario", "name", "law", "seed", "fingerprint")})
        write_json(job.path(out), res)
        if bar:
            bar(job)
    return {"total": len(jobs), "ran": len(todo), "skipped": len(jobs) - len(todo)}


def load_results(jobs: list[SweepJob], out: str | Path) -> dict[tuple[str, str, int], dict]:
    """(scenario name, law, seed) → metrics, for every finished job."""
    out = Path(out)
    found = {}
    for job in jobs:
        if is_done(job, out):
            found[job.name, job.law, job.seed] = json.loads(job.path(out).read_text())["metrics"]
    return found

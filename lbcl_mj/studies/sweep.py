"""Seed sweeps: every (scenario, law, seed), one result file per run, resumable, losing nothing;
and their aggregate (:func:`summarize`; written by ``report/summary.py``).

Layout of the output folder::

    DIR/runs/<scenario name>/<fingerprint>/<law>/seed<S>.json         a finished run (atomic)
    DIR/runs/<scenario name>/<fingerprint>/<law>/seed<S>.failed.json  a run that raised
    DIR/summary.md, summary.csv, summary.json                         the aggregate
    DIR/<scenario name>_boxplots.png                                  box plots per law

The fingerprint hashes the resolved scenario and its model, so a changed scenario with the same
name gets a folder of its own: earlier results are kept apart, never overwritten or mixed in.
Rerunning the same command skips every run whose file exists and validates (a dict with this
fingerprint and the metrics the summary needs; anything else is rerun, never trusted and never
crashed on). A run that raises is recorded as failed, with its error, and the sweep goes on;
the summary lists failures and a resume retries them. Ctrl-C stops within seconds (the pool
is terminated, queued Dask futures cancelled), keeps every finished result and says how many
runs are left. θ̂(0) depends only on the seed, so it is shared across laws within a seed.

Executors: a local process pool (default), or a Dask cluster (``--dask local|ADDRESS``,
studies/cluster.py), as for every study. Every run is deterministic, so the executor never
changes a number.
"""

from __future__ import annotations

import json
import sys
import time
import traceback
from collections.abc import Callable, Iterable
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from lbcl_mj import shipped
from lbcl_mj.errors import ConfigError
from lbcl_mj.io import write_json
from lbcl_mj.laws import BASELINE, LAWS
from lbcl_mj.scenario import load_scenario
from lbcl_mj.scenario.fingerprint import fingerprint
from lbcl_mj.scoring.metrics import improvement
from lbcl_mj.studies.cluster import imap_dask
from lbcl_mj.studies.jobs import Job, default_workers, run_job, warm_up_variants
from lbcl_mj.studies.paper import paper_reference
from lbcl_mj.studies.pool import imap_unordered
from lbcl_mj.studies.stats import describe

REQUIRED = (
    "rms_e",
    "rms_u",
    "rms_f",
    "rms_f_offtraj",
    "rel_f",
    "rel_f_offtraj",
    "diverged",
    "steps",
)
PAPER_DIR = shipped.scenarios() / "paper"
METRICS = ("rms_e", "rms_u", "rms_f", "rms_f_offtraj", "rel_f", "rel_f_offtraj")  # box plots too
# in the tables only (no box plot); their bootstrap uses its own generator, so adding them
# leaves every CI of METRICS as it was
EXTRA = (
    "rms_f_late",
    "rms_f_offtraj_late",
    "stack_rank_max",
    "stack_lambda_min_max",
    "f_band0",
    "f_band3",
    "coverage1",
)


@dataclass(frozen=True)
class SweepJob:
    scenario: str  # scenario file
    name: str  # scenario name (folder)
    law: str
    seed: int
    fingerprint: str  # hash of the resolved scenario and its model
    changes: tuple = ()  # ("section.key", value) set on the file (--set); in the fingerprint

    def path(self, out: Path, failed: bool = False) -> Path:
        folder = out / "runs" / self.name / self.fingerprint / self.law
        return folder / f"seed{self.seed}{'.failed' if failed else ''}.json"

    def describe(self) -> str:
        return f"{self.law} seed {self.seed} of {self.scenario}"


@dataclass
class Counts:
    total: int
    skipped: int  # found finished
    ran: int = 0  # finished now
    failed: int = 0  # raised now
    interrupted: bool = False
    left: int = field(default=0)  # not run when interrupted


def plan(
    scenarios: Iterable[str | Path],
    laws: list[str],
    seeds: list[int],
    changes: dict[str, Any] | None = None,
) -> list[SweepJob]:
    """Every combination, seed-major so partial sweeps hold complete seeds first; ``changes``
    (``--set``) apply to every scenario and are part of each one's fingerprint."""
    specs, names = [], set()
    for path in scenarios:
        sc = load_scenario(path, changes)
        if sc.name in names:
            raise ConfigError(f"{path}: scenario name {sc.name!r} is used twice in this sweep")
        names.add(sc.name)
        specs.append((str(path), sc.name, fingerprint(sc), sc.changes))
    return [SweepJob(p, n, law, s, fp, ch) for s in seeds for p, n, fp, ch in specs for law in laws]


def unmodified_paper(jobs: list[SweepJob]) -> set[str]:
    """Names of the sweep's scenarios that are the shipped paper scenarios, unmodified (only
    those are shown beside the paper's values)."""
    shipped = {}
    for path in sorted(PAPER_DIR.glob("*.toml")):
        shipped[load_scenario(path).name] = fingerprint(path)
    return {j.name for j in jobs if shipped.get(j.name) == j.fingerprint}


def read_result(job: SweepJob, out: Path) -> dict[str, Any] | None:
    """The metrics of a finished run whose file validates, else None (the run is redone)."""
    try:
        data = json.loads(job.path(out).read_text())
    except (OSError, ValueError):
        return None
    metrics = data.get("metrics") if isinstance(data, dict) else None
    if not (isinstance(metrics, dict) and data.get("fingerprint") == job.fingerprint):
        return None
    ok = all(
        k in metrics and (metrics[k] is None or isinstance(metrics[k], int | float))
        for k in REQUIRED
    )
    return metrics if ok else None


def execute(job: SweepJob) -> dict[str, Any]:
    """Run one job (in a worker); what its result file holds — or its failure's."""
    try:
        # Ctrl-C inside the loop raises KeyboardInterrupt here (run_job): not a finished run
        res = run_job(Job(job.scenario, job.law, job.seed, changes=tuple(job.changes)))
    except KeyboardInterrupt:
        raise
    except Exception as exc:  # recorded, and the sweep goes on
        lines = traceback.format_exception(exc)
        return {
            **asdict(job),
            "status": "failed",
            "error": f"{type(exc).__name__}: {exc}",
            "traceback": "".join(lines[-6:]),
        }
    return {**asdict(job), "status": "done", "metrics": res["metrics"]}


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


def _record(res: dict[str, Any], out: Path) -> SweepJob:
    """Write a result (or a failure) atomically; a success clears an earlier failure."""
    job = SweepJob(**{k: res[k] for k in ("scenario", "name", "law", "seed", "fingerprint")})
    if res["status"] == "done":
        write_json(job.path(out), res)
        job.path(out, failed=True).unlink(missing_ok=True)
    else:
        write_json(job.path(out, failed=True), res)
    return job


def sweep(
    jobs: list[SweepJob],
    out: str | Path,
    workers: int | None = None,
    dask: str | None = None,
    progress: Callable[[int, int], Progress] | None = Progress,
    client=None,
) -> Counts:
    """Run the jobs not yet finished, writing each result as it arrives (see the module);
    ``client``: a dask Client already connected to ``dask`` (``reach_dask``)."""
    out = Path(out)
    todo = [j for j in jobs if read_result(j, out) is None]
    counts = Counts(total=len(jobs), skipped=len(jobs) - len(todo))
    workers = default_workers() if workers is None else workers
    if not dask and workers > 1 and len(todo) > 1:
        # every variant compiled before the pool forks; a scenario that cannot run fails in
        # its own job, where the failure is recorded
        warm_up_variants(todo, quiet=True)
    bar = progress(len(todo), counts.skipped) if progress and todo else None
    results = (
        (res for _, res in imap_dask(execute, todo, workers, dask, client))
        if dask
        else (res for _, res in imap_unordered(execute, todo, workers))
    )
    try:
        for res in results:
            job = _record(res, out)
            counts.ran += res["status"] == "done"
            counts.failed += res["status"] != "done"
            if bar:
                bar(job)
    except KeyboardInterrupt:
        counts.interrupted = True
        counts.left = len(todo) - counts.ran - counts.failed
    return counts


def load_results(jobs: list[SweepJob], out: str | Path) -> dict[tuple[str, str, int], dict]:
    """(scenario name, law, seed) → metrics, for every finished job whose file validates."""
    out = Path(out)
    found = {}
    for job in jobs:
        metrics = read_result(job, out)
        if metrics is not None:
            found[job.name, job.law, job.seed] = metrics
    return found


def load_failures(jobs: list[SweepJob], out: str | Path) -> list[tuple[SweepJob, str]]:
    """(job, its error) for every job that raised and has not finished since."""
    out = Path(out)
    failures = []
    for job in jobs:
        path = job.path(out, failed=True)
        if read_result(job, out) is None and path.is_file():
            try:
                error = str(json.loads(path.read_text()).get("error", "unknown error"))
            except (OSError, ValueError, AttributeError):
                error = "unreadable failure record"
            failures.append((job, error))
    return failures


def summarize(
    results: dict[tuple[str, str, int], dict], paper: frozenset = frozenset()
) -> list[dict[str, Any]]:
    """Rows per (scenario, law, metric): stats of the metric and of the paired improvement."""
    rng, rng_extra = np.random.default_rng(0), np.random.default_rng(1)
    rows = []
    for name in sorted({k[0] for k in results}):
        laws = sorted({k[1] for k in results if k[0] == name}, key=law_order)
        for law in laws:
            seeds = sorted(k[2] for k in results if k[:2] == (name, law))
            for metric in METRICS + EXTRA:
                r = rng if metric in METRICS else rng_extra
                vals = [results[name, law, s].get(metric) for s in seeds]
                vals = [np.nan if v is None else v for v in vals]
                row = {
                    "scenario": name,
                    "law": law,
                    "metric": metric,
                    **describe(vals, r),
                    "paper": paper_reference(name, law, metric, paper),
                }
                paired = [s for s in seeds if (name, BASELINE, s) in results]
                if law != BASELINE and paired:
                    imps = [
                        improvement(
                            results[name, law, s].get(metric),
                            results[name, BASELINE, s].get(metric),
                        )
                        for s in paired
                    ]
                    row["improvement"] = describe(imps, r)
                row["diverged"] = sum(bool(results[name, law, s]["diverged"]) for s in seeds)
                row["truth_invalid"] = sum(
                    not results[name, law, s].get("truth_valid", True) for s in seeds
                )
                rows.append(row)
    return rows


def law_order(law: str) -> int:
    """Registration order of the laws (the paper's three first); unknown names last."""
    return list(LAWS).index(law) if law in LAWS else len(LAWS)

"""A study's finished jobs, one file each, so that an interrupted study — or one whose cluster
went away — resumes where it stopped (``sweep`` keeps its runs the same way, as JSON).

Layout: ``OUT/jobs/<key>.pkl``, written atomically as each result arrives (io.py). The key
is SHA-256 over the job (every field: scenario path, law, seed, variant, …), the resolved
scenario's fingerprint (its values and model text: scenario/fingerprint.py) and the code that
makes a result (:func:`code_hash`: every source file of the package but the ones that only
read results — ``report/``, ``cli/``, ``api.py`` and the studies' plans and tables, all of
``studies/`` but the modules that run a job — and the versions of the libraries that can
change a number, runs.environment): a stored result is reused only for the same job of the
same scenario by the same code, so resuming never changes a number, while an edit of a report
or a table keeps every stored run. A file that does not read
back (truncated by a crash, another version's) is ignored and its job rerun. Delete the
folder to run a study afresh.
"""

from __future__ import annotations

import functools
import hashlib
import json
import pickle
from pathlib import Path
from typing import Any

from lbcl_mj.io import atomic_path

PACKAGE_DIR = Path(__file__).resolve().parents[1]
FOLDER = "jobs"  # the store's folder inside a study's output folder


READERS = ("report/", "cli/", "api.py", "studies/")  # read results, make none …
MAKERS = ("studies/jobs.py", "studies/oracle.py")  # … but these, which run the jobs


def makes_results(rel: str, runner: str | None = None) -> bool:
    """Whether the source file ``rel`` (relative to the package) can change a job's result;
    ``runner``: the file of the function that runs the jobs (it does)."""
    reader = rel.startswith(READERS) and rel not in MAKERS
    return not reader or rel == runner


@functools.cache
def code_hash(runner: str | None = None) -> str:
    """SHA-256 of the package's sources that make results (:func:`makes_results`) and the
    versions of its dependencies."""
    from lbcl_mj.runs import environment

    h = hashlib.sha256(json.dumps(environment(), sort_keys=True).encode())
    for path in sorted(PACKAGE_DIR.rglob("*.py")):
        rel = path.relative_to(PACKAGE_DIR).as_posix()
        if makes_results(rel, runner) and not rel.startswith("_shipped/"):
            h.update(rel.encode() + b"\0" + path.read_bytes())
    return h.hexdigest()


def runner_file(fn) -> str | None:
    """The package-relative file of ``fn``'s module (None outside the package)."""
    module = getattr(fn, "__module__", "") or ""
    if not module.startswith("lbcl_mj."):
        return None
    return module.removeprefix("lbcl_mj.").replace(".", "/") + ".py"


@functools.cache
def _scenario_fingerprint(scenario: str, changes: tuple) -> str:
    from lbcl_mj.scenario import load_scenario
    from lbcl_mj.scenario.fingerprint import fingerprint

    return fingerprint(load_scenario(scenario, dict(changes)))


class Store:
    """Finished results of jobs (any picklable job with ``scenario`` and ``changes``) run by
    ``fn`` (its module's source is part of the key)."""

    def __init__(self, folder: str | Path, fn=None) -> None:
        self.folder, self.runner = Path(folder), runner_file(fn)

    def key(self, job: Any) -> str:
        h = hashlib.sha256(code_hash(self.runner).encode())
        h.update(_scenario_fingerprint(str(job.scenario), tuple(job.changes)).encode())
        h.update(pickle.dumps(job, protocol=5))
        return h.hexdigest()[:32]

    def path(self, job: Any) -> Path:
        return self.folder / f"{self.key(job)}.pkl"

    def read(self, job: Any) -> Any | None:
        """The stored result of ``job``, or None (not run, or a file that does not read)."""
        path = self.path(job)
        try:
            with open(path, "rb") as fh:
                stored = pickle.load(fh)
        except Exception:  # not run yet, truncated, or written by another version: run it
            return None
        if not (isinstance(stored, dict) and stored.get("key") == path.stem):
            return None
        return stored["result"]

    def write(self, job: Any, result: Any) -> None:
        path = self.path(job)
        with atomic_path(path) as tmp, open(tmp, "wb") as fh:
            pickle.dump({"key": path.stem, "result": result}, fh, protocol=5)

"""A study's finished jobs, one file each, so that an interrupted study — or one whose cluster
went away — resumes where it stopped (``sweep`` keeps its runs the same way, as JSON).

Layout: ``OUT/jobs/<key>.pkl``, written atomically as each result arrives (io.py). The key
is SHA-256 over the job (every field: scenario path, law, seed, variant, …), the resolved
scenario's fingerprint (its values and model text: scenario/fingerprint.py) and the code
(every source file of the package, and the versions of the libraries that can change a
number, runs.environment): a stored result is reused only for the same job of the same
scenario by the same code, so resuming never changes a number. A file that does not read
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


@functools.cache
def code_hash() -> str:
    """SHA-256 of every source file of the package and the versions of its dependencies."""
    from lbcl_mj.runs import environment

    h = hashlib.sha256(json.dumps(environment(), sort_keys=True).encode())
    for path in sorted(PACKAGE_DIR.rglob("*.py")):
        h.update(path.relative_to(PACKAGE_DIR).as_posix().encode() + b"\0")
        h.update(path.read_bytes())
    return h.hexdigest()


@functools.cache
def _scenario_fingerprint(scenario: str, changes: tuple) -> str:
    from lbcl_mj.scenario import load_scenario
    from lbcl_mj.scenario.fingerprint import fingerprint

    return fingerprint(load_scenario(scenario, dict(changes)))


class Store:
    """Finished results of jobs (any picklable job with ``scenario`` and ``changes``)."""

    def __init__(self, folder: str | Path) -> None:
        self.folder = Path(folder)

    def key(self, job: Any) -> str:
        h = hashlib.sha256(code_hash().encode())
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
        except FileNotFoundError:
            return None
        except Exception:  # truncated, or written by another version: rerun
            return None
        if not (isinstance(stored, dict) and stored.get("key") == path.stem):
            return None
        return stored["result"]

    def write(self, job: Any, result: Any) -> None:
        path = self.path(job)
        with atomic_path(path) as tmp, open(tmp, "wb") as fh:
            pickle.dump({"key": path.stem, "result": result}, fh, protocol=5)

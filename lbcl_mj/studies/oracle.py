"""The oracle study: θ* of a scenario, fitted once and cached on disk (``identify/oracle.py``
does the fitting).

θ* depends on the scenario and its model only — not on the laws or seeds a comparison runs:
the fit starts from ``oracle.restarts`` draws of the scenario's θ̂(0) distribution and from
the paper's three laws' θ̂(T) of the scenario's own seed (reused when the comparison ran it,
else run here). On the 8 paper and arm scenarios, 3 random starts plus these warm starts
reached the best cost that 5 plus the warm starts reached, within 1 %, on every one
(docs/decisions.md, "Oracle").

The cache key is the scenario's fingerprint (its resolved values and model text; the name,
description and default law do not enter) and :data:`VERSION` of the procedure; the file is
``$LBCL_MJ_CACHE/oracle/<key>.npz`` (default ``$XDG_CACHE_HOME/lbcl_mj`` or
``~/.cache/lbcl_mj``), written atomically. The fit runs on one BLAS thread (its matrices are
small: on a loaded machine more threads only wait for each other).
"""

from __future__ import annotations

import os
import sys
import zipfile
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from threadpoolctl import threadpool_limits

from lbcl_mj.identify.oracle import REGIONS, OracleFit, oracle_for
from lbcl_mj.io import atomic_path
from lbcl_mj.laws import paper_laws
from lbcl_mj.runs import run, whole
from lbcl_mj.scenario import load_scenario
from lbcl_mj.scenario.fingerprint import fingerprint
from lbcl_mj.sim import build

Array = np.ndarray
VERSION = 3  # of the fitting procedure (3: identify/trust_region.py); a change misses the cache
LAWS = paper_laws()  # whose θ̂(T) at the scenario's seed warm-start the fit


def cache_root() -> Path:
    env = os.environ
    base = env.get("LBCL_MJ_CACHE") or (
        Path(env.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "lbcl_mj"
    )
    return Path(base)


def oracle_key(sc, region: str = REGIONS[0]) -> str:
    """What θ* depends on: the resolved scenario (not its name, description or law), its model
    and the region it is fitted on."""
    fp = fingerprint(sc, ignore=("name", "description", "law"))
    return f"v{VERSION}-{fp}" + ("" if region == REGIONS[0] else "-trajectory")


def _warn(text: str) -> None:
    print(f"lbcl-mj: warning: {text}", file=sys.stderr)


def _load(path: Path) -> OracleFit | None:
    """The cached θ*, or None: absent, or damaged (said in one line; it is fitted again and
    the entry overwritten — a cache never costs a result)."""
    if not path.is_file():
        return None
    try:
        with np.load(path) as z:
            return OracleFit(
                z["theta"],
                float(z["cost"]),
                float(z["rms_train"]),
                tuple(z["costs"].tolist()),
                float(z["sigma"]),
            )
    except (OSError, ValueError, KeyError, EOFError, zipfile.BadZipFile) as exc:
        _warn(f"the cached θ* {path} does not load ({type(exc).__name__}): fitting it again")
        return None


def _save(path: Path, fit: OracleFit) -> None:
    """Cache θ*; a cache location that cannot be written is skipped with a warning (the fit is
    returned all the same)."""
    try:
        _write(path, fit)
    except OSError as exc:
        _warn(
            f"θ* not cached: {path.parent} cannot be written ({exc.strerror or exc}); set "
            "LBCL_MJ_CACHE to a writable folder to keep oracle fits between runs"
        )


def _write(path: Path, fit: OracleFit) -> None:
    with atomic_path(path, suffix=".npz") as tmp:
        np.savez(
            tmp,
            theta=fit.theta,
            cost=fit.cost,
            rms_train=fit.rms_train,
            costs=np.array(fit.costs),
            sigma=fit.sigma,
        )


def warm_starts(sc) -> list[Array]:
    """The paper's three laws' θ̂(T) at the scenario's seed."""
    return [whole(run(sc, law, sc.seed)[0]).theta_final for law in LAWS]


def scenario_oracle(
    sc, setup, warm: dict[str, Array] | None = None, region: str = REGIONS[0]
) -> tuple[OracleFit, bool]:
    """(θ* of ``sc`` fitted on ``region`` (oracle.REGIONS), whether it came from the cache);
    ``warm``: the laws' θ̂(T) at ``sc.seed`` if the caller has them."""
    path = _path(sc, region)
    cached = _load(path)
    if cached is not None:
        return cached, True
    starts = [warm[law] for law in LAWS] if warm and set(LAWS) <= set(warm) else warm_starts(sc)
    with threadpool_limits(limits=1, user_api="blas"):
        fit = oracle_for(setup, starts, region)
    _save(path, fit)
    return fit, False


def _path(sc, region: str) -> Path:
    return cache_root() / "oracle" / f"{oracle_key(sc, region)}.npz"


def cached_oracle(sc, region: str = REGIONS[0]) -> OracleFit | None:
    """θ* of ``sc`` on ``region`` from the cache, or None (not fitted yet, or damaged)."""
    return _load(_path(sc, region))


@dataclass(frozen=True, eq=False)
class OracleTask:
    """One oracle fit as a pool job (``lbcl-mj compare`` fits θ* and θ*_traj beside its runs);
    compared and hashed by identity (its warm starts are arrays)."""

    scenario: str  # path of the scenario file
    changes: tuple[tuple[str, Any], ...]  # as the comparison's jobs
    region: str
    warm: tuple[tuple[str, Array], ...] | None  # (law, θ̂(T) at the scenario's seed), if run

    def describe(self) -> str:
        return f"oracle θ* on {self.region} of {Path(self.scenario).stem}"


def fit_task(task: OracleTask) -> OracleFit:
    """Run an :class:`OracleTask` (from the cache if another process has fitted it since)."""
    sc = load_scenario(task.scenario, dict(task.changes))
    with build(sc) as setup:
        return scenario_oracle(sc, setup, dict(task.warm) if task.warm else None, task.region)[0]

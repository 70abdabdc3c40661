"""The tuning protocol (``lbcl-mj tune``): every law's adaptation gain chosen the same way, on
seeds no report uses, so that a comparison is between laws at their best, not at the paper's
gains (which were tuned for neither law).

Protocol (version :data:`PROTOCOL`), the same for every law and comparator:

- **What is tuned**: the law's adaptation gain Γ(0) = c·``gains.Gamma0``·I, one scalar c per
  law; every other gain stays the scenario's — the feedback gains k1, α1, α2, kΔ (the loop the
  laws share), and γ1, γ2, γ3, β (each law's structure as published).
- **Budget**: the same grid for every law, :data:`GRID` (c = 0.1 … 316 in half-decade steps,
  8 points), on the same :data:`SEEDS` (1000–1002: the reporting seeds are 0–999, and a
  comparison warns when one of its seeds is a tuning seed), on the scenario as it is (its
  duration, reference, sensing): 8 × 3 runs per law.
- **Criterion** (:data:`CRITERION`): the end-of-run near-data error — the mean ‖f − Φ(·, θ̂(T))‖
  over the banded test points within the first band of the run's own visited states
  (``f_band0``, identify/bands.py), relative to f̂ ≡ 0's there (``f_band0_zero``) — median
  over the tuning seeds. A run scores +∞ when it diverged, when its truth check failed, or
  when its f̂ blew up on the way (:data:`BLOWN`: RMS ‖f − f̂‖ along the run above 10× f̂ ≡ 0's,
  the rule that flags the RLS comparator as diverged): a gain that ends well after a transient
  of |f̂| ≫ |f| is not one a user would choose. A grid point is eligible only when every
  tuning seed scores; the least median of the eligible wins; a tie goes to the c nearest the
  published c = 1 (in log scale).
- A choice on the grid's edge is reported as such (the optimum may lie beyond it).

The result is cached per scenario like θ* (``$LBCL_MJ_CACHE/tuning/<key>.json``, the key the
scenario's fingerprint without name, description, law and [tuned], and the protocol's
version), and ``lbcl-mj tune --write`` stores it in the scenario file's [tuned] section
(schema.TunedConfig), so the shipped scenarios carry their tuned gains and the main job never
tunes on its first run.
"""

from __future__ import annotations

import dataclasses
import json
import math
import re
import sys
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from lbcl_mj.io import write_text
from lbcl_mj.scenario import Scenario, load_scenario
from lbcl_mj.scenario.fingerprint import fingerprint
from lbcl_mj.sim import applicable_laws
from lbcl_mj.studies.jobs import Job, Workers, run_jobs
from lbcl_mj.studies.oracle import cache_root

PROTOCOL = 2  # 2: the blow-up rule (BLOWN) and every tuning seed must score
GRID = tuple(float(f"{10 ** (k / 2):.3g}") for k in range(-2, 6))  # c: 0.1, 0.316, …, 316
SEEDS = (1000, 1001, 1002)  # tuning seeds; reports use 0–999
CRITERION = (
    "f_band0 / f_band0_zero at T (median over the tuning seeds; a gain whose run diverged or "
    "blew up along the run on any of them is not eligible)"
)
KEY = "gains.Gamma0"  # the one gain the protocol tunes (Γ(0) = c·Gamma0·I)
BLOWN = 10.0  # RMS ‖f − f̂‖ along the run / f̂ ≡ 0's above which f̂ blew up on the way


def criterion(metrics: Mapping[str, Any]) -> float:
    """A run's score: its end-of-run near-data error relative to f̂ ≡ 0's (+∞ when it
    diverged, its truth check failed or its f̂ blew up along the run: not a score)."""
    if metrics.get("diverged") or not metrics.get("truth_valid", True):
        return math.inf
    along, reference = metrics.get("rms_f"), metrics.get("rms_f_reference")
    if along is not None and reference and not along <= BLOWN * reference:  # NaN too
        return math.inf
    zero = metrics.get("f_band0_zero")
    value = metrics.get("f_band0")
    if value is None or not zero or not math.isfinite(value):
        return math.inf
    return float(value) / float(zero)


def grid_score(per_seed: Sequence[float]) -> float:
    """A grid point's score: the median criterion over the tuning seeds, +∞ unless every
    seed scores (one seed's blow-up makes the gain ineligible)."""
    if not all(math.isfinite(v) for v in per_seed):
        return math.inf
    return float(np.median(per_seed))


def choose(scores: Sequence[float], grid: Sequence[float] = GRID) -> int:
    """The index of the least score; a tie goes to the grid point nearest c = 1 (log scale)."""
    order = sorted(range(len(grid)), key=lambda i: (scores[i], abs(math.log(grid[i]))))
    return order[0]


@dataclass(frozen=True, kw_only=True)
class Tuning:
    """What the protocol found for one scenario."""

    laws: tuple[str, ...]
    grid: tuple[float, ...]
    seeds: tuple[int, ...]
    gamma0: float  # the scenario's published Γ(0) scale, gains.Gamma0
    per_seed: dict[str, list[list[float]]]  # law → per grid point, the criterion per seed
    scale: dict[str, float]  # law → the chosen c
    protocol: int = PROTOCOL
    source: str = "scan"  # "scan" (run now), "cache", or "scenario" (its [tuned] section)
    extra: dict[str, Any] = field(default_factory=dict)

    def scores(self, law: str) -> list[float]:
        """The score per grid point (:func:`grid_score`)."""
        return [grid_score(v) for v in self.per_seed[law]]

    def on_edge(self, law: str) -> bool:
        """Whether the choice is the grid's first or last point (its optimum may lie past)."""
        return self.scale[law] in (self.grid[0], self.grid[-1])

    def changes(self, law: str) -> tuple[tuple[str, float], ...]:
        """The scenario changes that run ``law`` tuned."""
        return ((KEY, self.scale[law] * self.gamma0),)

    def to_dict(self) -> dict[str, Any]:
        return {
            "protocol": self.protocol,
            "criterion": CRITERION,
            "tuned_key": KEY,
            "laws": list(self.laws),
            "grid": list(self.grid),
            "seeds": list(self.seeds),
            "gamma0": self.gamma0,
            "per_seed": {  # ∞ (not a score) as null: strict JSON
                law: [[v if math.isfinite(v) else None for v in vs] for vs in per]
                for law, per in self.per_seed.items()
            },
            "scale": self.scale,
            "source": self.source,
        }

    @staticmethod
    def from_dict(d: Mapping[str, Any], source: str) -> Tuning:
        return Tuning(
            laws=tuple(d["laws"]),
            grid=tuple(float(c) for c in d["grid"]),
            seeds=tuple(int(s) for s in d["seeds"]),
            gamma0=float(d["gamma0"]),
            per_seed={
                k: [[math.inf if x is None else float(x) for x in v] for v in vs]
                for k, vs in d["per_seed"].items()
            },
            scale={k: float(v) for k, v in d["scale"].items()},
            protocol=int(d["protocol"]),
            source=source,
        )


def tuning_key(sc: Scenario) -> str:
    """What the tuning depends on: the resolved scenario (not its name, description, law or
    [tuned]), its model, and the protocol."""
    return f"v{PROTOCOL}-{fingerprint(sc, ignore=('name', 'description', 'law'))}"


def _cache_path(sc: Scenario) -> Path:
    return cache_root() / "tuning" / f"{tuning_key(sc)}.json"


def _warn(text: str) -> None:
    print(f"lbcl-mj: warning: {text}", file=sys.stderr)


def cached_tuning(sc: Scenario) -> Tuning | None:
    """The tuning of ``sc`` from the cache, or None (absent, from another protocol, or
    damaged — then said in one line: it is tuned again)."""
    path = _cache_path(sc)
    if not path.is_file():
        return None
    try:
        tuning = Tuning.from_dict(json.loads(path.read_text(encoding="utf-8")), "cache")
    except (OSError, ValueError, KeyError, TypeError) as exc:
        _warn(f"the cached tuning {path} does not load ({type(exc).__name__}): tuning again")
        return None
    return tuning if tuning.protocol == PROTOCOL else None


def _save(sc: Scenario, tuning: Tuning) -> None:
    path = _cache_path(sc)
    try:
        write_text(path, json.dumps(tuning.to_dict(), indent=1))
    except OSError as exc:
        _warn(
            f"tuning not cached: {path.parent} cannot be written ({exc.strerror or exc}); set "
            "LBCL_MJ_CACHE to a writable folder to keep it between runs"
        )


def from_scenario(sc: Scenario, laws: Sequence[str] = ()) -> Tuning | None:
    """The tuning the scenario file carries ([tuned], written by ``tune --write``), if it is of
    this protocol and covers ``laws``."""
    tu = sc.tuned
    if tu.protocol != PROTOCOL or not tu.laws or not set(laws) <= set(tu.laws):
        return None
    scale = dict(zip(tu.laws, tu.scale, strict=True))
    return Tuning(
        laws=tuple(tu.laws),
        grid=GRID,
        seeds=tuple(tu.seeds),
        gamma0=sc.gains.Gamma0,
        per_seed={},
        scale={law: scale[law] for law in tu.laws},
        source="scenario",
    )


def plan(scenario: str, sc: Scenario, laws: Sequence[str], seeds=SEEDS, grid=GRID) -> list[Job]:
    """The protocol's runs: every law × grid point × tuning seed."""
    return [
        Job(scenario, law, s, changes=(*sc.changes, (KEY, c * sc.gains.Gamma0)))
        for law in laws
        for c in grid
        for s in seeds
    ]


def gather(
    jobs: Sequence[Job], results: Sequence[Mapping[str, Any]], sc: Scenario, laws, seeds, grid
) -> Tuning:
    """The scan's results as a :class:`Tuning` (the choice per law by :func:`choose`)."""
    score = {(j.law, j.changes[-1][1], j.seed): criterion(r["metrics"]) for j, r in zip(
        jobs, results, strict=True
    )}  # fmt: skip
    per_seed = {
        law: [[score[law, c * sc.gains.Gamma0, s] for s in seeds] for c in grid] for law in laws
    }
    scale = {}
    for law in laws:
        scale[law] = grid[choose([grid_score(v) for v in per_seed[law]], grid)]
    return Tuning(
        laws=tuple(laws),
        grid=tuple(grid),
        seeds=tuple(seeds),
        gamma0=sc.gains.Gamma0,
        per_seed=per_seed,
        scale=scale,
    )


def tune(
    scenario: str | Path,
    laws: Sequence[str] | None = None,
    workers: Workers = None,
    progress: Callable | None = None,
    changes: Mapping[str, Any] | None = None,
    use_cache: bool = True,
    *,
    seeds: Sequence[int] = SEEDS,
    grid: Sequence[float] = GRID,
) -> Tuning:
    """Run the protocol on ``scenario`` (module docstring) for ``laws`` (default: every
    registered one), or take it from the cache; the result is cached. ``seeds`` and ``grid``
    other than the protocol's (a test's smaller scan) are neither read from nor written to
    the cache."""
    sc = load_scenario(scenario, changes)
    laws = tuple(laws or applicable_laws(sc))
    protocol = tuple(seeds) == SEEDS and tuple(grid) == GRID
    hit = known(sc) if protocol else None
    if use_cache and hit is not None and set(laws) <= set(hit.laws):
        return hit
    todo = tuple(law for law in laws if not use_cache or hit is None or law not in hit.laws)
    jobs = plan(str(scenario), sc, todo, seeds, grid)
    results = run_jobs(jobs, workers, progress)
    tuning = gather(jobs, results, sc, todo, seeds, grid)
    if hit is not None:  # the laws known before (the scan's choice wins), and the new ones
        tuning = merged(hit, tuning)
    if protocol:
        _save(sc, tuning)
    return tuning


def merged(old: Tuning, new: Tuning) -> Tuning:
    """``old``'s laws and ``new``'s in one tuning (same protocol, grid and seeds)."""
    laws = (*old.laws, *(law for law in new.laws if law not in old.laws))
    return dataclasses.replace(
        new,
        laws=laws,
        per_seed={**old.per_seed, **new.per_seed},
        scale={**old.scale, **new.scale},
    )


def known(sc: Scenario) -> Tuning | None:
    """What is known of the tuning of ``sc`` without a scan: the file's [tuned] and the
    cache's, merged (the file's choice wins for a law both have); None when neither has one."""
    mine, cached = from_scenario(sc), cached_tuning(sc)
    if mine is None or cached is None:
        return mine or cached
    return merged(cached, mine)


def tuned_for(sc: Scenario, laws: Sequence[str]) -> Tuning | None:
    """The tuning a comparison uses without running the scan (:func:`known`); None when it
    does not cover ``laws``."""
    found = known(sc)
    return found if found is not None and set(laws) <= set(found.laws) else None


SECTION = re.compile(r"^\[tuned\][^\n]*\n(?:(?!\[)[^\n]*\n?)*", re.M)


def tuned_section(tuning: Tuning) -> str:
    """The [tuned] section ``--write`` puts in a scenario file."""
    laws = ", ".join(f'"{law}"' for law in tuning.laws)
    scales = ", ".join(f"{tuning.scale[law]:g}" for law in tuning.laws)
    return (
        f"[tuned]  # written by `lbcl-mj tune --write` (studies/tune.py): Γ(0) = scale·Gamma0\n"
        f"protocol = {tuning.protocol}\n"
        f'criterion = "{CRITERION}"\n'
        f"seeds = [{', '.join(map(str, tuning.seeds))}]\n"
        f"laws = [{laws}]\n"
        f"scale = [{scales}]\n"
    )


def write_tuned(path: Path, tuning: Tuning) -> None:
    """Replace (or append) the scenario file's [tuned] section, atomically; the rest of the
    file — its comments and layout — is kept byte for byte."""
    text = path.read_text(encoding="utf-8")
    section = tuned_section(tuning)
    if SECTION.search(text):
        new = SECTION.sub(lambda _: section, text, count=1)
    else:
        new = text.rstrip("\n") + "\n\n" + section
    write_text(path, new)

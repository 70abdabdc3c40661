"""The excitation study (``lbcl-mj excitation-study``): where is f learned, as the reference
excites more of Ω? A graded family of references (``scenarios/excitation/``: the circle, two
Lissajous curves, multisines of 2, 4 and 8 sines per joint, two smooth random trajectories) on
the paper's plant and the arm, all inside Ω = [−1, 1]⁴.

Per scenario and seed: Algorithm 1, Algorithm 2 and the baseline with the paper's window
stack, Algorithm 1 with the maxmin stack, and Algorithm 1 and the baseline with the dither
off (γ3 = 0, so that an improvement is not the baseline's drift along the dither); the RBF
comparator (``rbf_cl``, network/rbf.py) with and without the dither; Algorithm 1, the
baseline and the RBF comparator tuned (their Γ(0) scale from the tuning protocol,
studies/tune.py: the scenario's [tuned], else the cache, else a scan first); and Algorithm 1
with the exact acceleration in its stack (the oracle that splits the law's error from the
observer's, ``stack.acceleration = "exact"``). Each run
reports its coverage of Ω (the fraction of Ω within 0.1 and 0.3 half-widths of the visited
states), its stack's excitation (max λmin, the FE time) and its errors by distance from the
data (``identify/bands.py``); the best fit to the reference's data (θ*_traj,
``studies/oracle.py``) is scored on the same bands around the reference's states.
``report/excitation.py`` writes the tables, with Wilson intervals on the FE counts and paired
bootstrap intervals on the improvements.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from lbcl_mj import shipped
from lbcl_mj.identify.bands import band_metrics, bands_of, coverage
from lbcl_mj.identify.oracle import training_set
from lbcl_mj.scenario import load_scenario
from lbcl_mj.sim import build
from lbcl_mj.studies.jobs import Job, Workers, collect, run_jobs
from lbcl_mj.studies.oracle import scenario_oracle
from lbcl_mj.studies.paper import LAWS
from lbcl_mj.studies.tune import Tuning, tune, tuned_for

FAMILIES = (
    "circle",
    "lissajous_1_2",
    "lissajous_2_3",
    "multisine_2",
    "multisine_4",
    "multisine_8",
    "random_0",
    "random_1",
)
PLANTS = ("paper", "arm")
MAXMIN = "alg1 maxmin"  # Algorithm 1 with the maxmin stack
OFF = " γ3 = 0"  # the dither off: the fair comparison of the headline (studies/compare.py)
TUNED = " tuned"  # at the law's tuned Γ(0) (studies/tune.py)
EXACT = "alg1 exact q̈"  # Algorithm 1 with the exact acceleration in its stack (an oracle)
RBF = "rbf_cl"  # the linear-in-parameters comparator
TUNED_LAWS = ("alg1", "baseline", RBF)
VARIANTS = (
    *LAWS,
    MAXMIN,
    "alg1" + OFF,
    "baseline" + OFF,
    RBF,
    RBF + OFF,
    *(law + TUNED for law in TUNED_LAWS),
    EXACT,
)
CURVE_POINTS = 2000  # states of the reference the best fit is scored around


def study_scenarios() -> list[Path]:
    folder = shipped.scenarios() / "excitation"
    return [folder / f"{plant}_{family}.toml" for plant in PLANTS for family in FAMILIES]


def plan(
    scenarios: list[Path], seeds: list[int], tunings: dict[str, Tuning], base=()
) -> tuple[list[Job], list[tuple[str, str]]]:
    """Jobs and, per job, (scenario, variant); ``tunings``: scenario → its tuning."""
    jobs, keys = [], []

    def add(path, variant, law, seed, changes=()) -> None:
        jobs.append(Job(str(path), law, seed, changes=(*base, *changes)))
        keys.append((str(path), variant))

    for path in scenarios:
        tuning = tunings[str(path)]
        for seed in seeds:
            for law in (*LAWS, RBF):
                add(path, law, law, seed)
            add(path, MAXMIN, "alg1", seed, (("stack.policy", "maxmin"),))
            for law in ("alg1", "baseline", RBF):
                add(path, law + OFF, law, seed, (("gains.gamma3", 0.0),))
            for law in TUNED_LAWS:
                add(path, law + TUNED, law, seed, tuning.changes(law))
            add(path, EXACT, "alg1", seed, (("stack.acceleration", "exact"),))
    return jobs, keys


def tunings_of(scenarios: list[Path], workers: Workers, progress=None) -> dict[str, Tuning]:
    """Every scenario's tuning of :data:`TUNED_LAWS` (studies/tune.py: its file's, the
    cache's, or a scan run now)."""
    out = {}
    for path in scenarios:
        found = tuned_for(load_scenario(path), TUNED_LAWS)
        out[str(path)] = found or tune(path, TUNED_LAWS, workers, progress)
    return out


@dataclass(frozen=True, kw_only=True)
class Excitation:
    seeds: list[int]
    scenarios: list[Path]
    rows: dict[tuple[str, str], list[dict[str, Any]]]  # (scenario, variant) → metrics per seed
    best: dict[str, dict[str, float]]  # scenario → the best fit's band errors and coverage


def best_fit(path: Path, base=()) -> dict[str, float]:
    """θ*_traj of the scenario scored on the bands around the reference's own states."""
    sc = load_scenario(path, dict(base))
    with build(sc) as setup:
        fit, _ = scenario_oracle(sc, setup, None, "trajectory")
        X, _ = training_set(setup, 0, CURVE_POINTS, np.random.default_rng(0))
        n = setup.net.n_out
        bands = bands_of(setup, {"q": X[:, :n], "qd": X[:, n:]})
        out = band_metrics(bands, setup.net.forward(bands.X, fit.theta))
        out.update(coverage(bands))
    return out


def excitation_study(
    seeds: list[int],
    workers: Workers = None,
    scenarios: list[Path] | None = None,
    progress=None,
    changes: Mapping[str, Any] | None = None,
) -> Excitation:
    """Every variant × seed on every graded reference, and the best fits; ``changes``:
    scenario keys set for every run and fit (``--set``, ``--duration``), the tuned gains the
    files' own."""
    scenarios = scenarios or study_scenarios()
    base = tuple((changes or {}).items())
    jobs, keys = plan(scenarios, seeds, tunings_of(scenarios, workers, progress), base)
    results = run_jobs(jobs, workers, progress)
    key_of = dict(zip(jobs, keys, strict=True))
    rows = collect(jobs, results, key_of.__getitem__)
    best = {}
    for i, p in enumerate(scenarios, 1):
        if progress is not None:
            progress(i, len(scenarios), f"best fit θ*_traj of {Path(p).stem}")
        best[str(p)] = best_fit(p, base)
    return Excitation(seeds=seeds, scenarios=scenarios, rows=rows, best=best)

"""Every shipped scenario × law, seed 0, its full duration: the metrics stay as recorded.

``tests/data/seed0_metrics.json`` holds every scalar metric of each of these runs as computed
before the restructuring named in its ``source``; a change that alters any of them by more
than :data:`REL` relative is a change of results, not a refactor, and must say so. Integers,
flags and words must be equal. The rule's three exceptions, each measured when it was made:

- :data:`ROUNDOFF` metrics are round-off by definition — λmin of a rank-deficient ΣΦ′ᵀΦ′
  (≈ ±1e-14), the MuJoCo–Pinocchio residual (≈ 1e-14) — and are held to an absolute bound;
- :data:`CHAOTIC` runs amplify round-off past any tolerance: a one-ulp change of θ̂(0) grows
  to O(1) within the run (:func:`test_the_chaotic_runs_amplify_one_ulp`), and the unchanged
  recording commit run on another CPU (another OpenBLAS kernel) gives rms_f 8.88 for 6.14. For
  them only the flags (diverged, truth_valid, steps) are compared;
- :data:`SENSITIVE` runs amplify round-off ~10⁶-fold: the recording commit on another CPU
  differs by 1.2e-9; they are held to the looser bound given.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
from conftest import REPO

from lbcl_mj.runs import run as lbcl_run
from lbcl_mj.scenario import load_scenario
from lbcl_mj.studies.jobs import Job, run_jobs

RECORDED = json.loads((REPO / "tests" / "data" / "seed0_metrics.json").read_text())["runs"]
# every scenario that shipped when the metrics were recorded (the graded-excitation family of
# scenarios/excitation/ came later; test_scenarios.py loads it, test_excitation.py runs it)
SCENARIOS = sorted(
    p for p in (REPO / "scenarios").rglob("*.toml") if f"{p.parent.name}/{p.stem}/alg1" in RECORDED
)
LAWS = ("alg1", "alg2", "baseline")
REL = 1e-9  # issue 24: arithmetic may be reordered (Cholesky solves, a rank-k update, exp)
ROUNDOFF = {  # absolute bounds; measured changes: ≤ 1.04e-12, ≤ 3.5e-13, ≤ 1.8e-14 rad/s²
    "stack_lambda_min_final": 1e-10,
    "stack_lambda_min_max": 1e-10,
    "truth_residual_max": 1e-12,
}
CHAOTIC = {"n_dof/puma3dof/alg1", "n_dof/puma3dof/alg2"}
SENSITIVE = {"arm/vertical_circular/alg1": 1e-7}  # measured: 8.3e-11 here, 1.2e-9 across CPUs
FLAGS = ("diverged", "divergence_reason", "interrupted", "truth_valid", "steps", "steps_planned")


def _key(path: Path, law: str) -> str:
    return f"{path.parent.name}/{path.stem}/{law}"


@pytest.fixture(scope="module")
def results():
    jobs = [Job(str(p), law, 0) for p in SCENARIOS for law in LAWS]
    done = run_jobs(jobs, workers=2)
    return {_key(Path(j.scenario), j.law): r["metrics"] for j, r in zip(jobs, done, strict=True)}


def test_every_recorded_run_is_a_shipped_scenario_and_law():
    assert sorted(RECORDED) == sorted(_key(p, law) for p in SCENARIOS for law in LAWS)
    assert len(SCENARIOS) == 19


@pytest.mark.parametrize("run", sorted(RECORDED))
def test_seed0_metrics_equal_the_recorded_ones(run, results):
    m = results[run]
    for key, value in RECORDED[run].items():
        if run in CHAOTIC:
            if key in FLAGS:
                assert m[key] == value, key
        elif isinstance(value, float) and not isinstance(m[key], bool):
            rel, absolute = SENSITIVE.get(run, REL), ROUNDOFF.get(key, 0.0)
            assert math.isclose(m[key], value, rel_tol=rel, abs_tol=absolute), (key, m[key], value)
        else:
            assert m[key] == value, key


@pytest.mark.parametrize("run", sorted(CHAOTIC))
def test_the_chaotic_runs_amplify_one_ulp(run):
    """θ̂(0) and θ̂(0)·(1 + 2⁻⁵²) — one ulp apart — end 20 s later more than 1e-6 apart."""
    name, stem, law = run.split("/")
    sc = load_scenario(REPO / "scenarios" / name / f"{stem}.toml", {"sim.duration": 20.0})
    a, theta0 = lbcl_run(sc, law, 0)
    b, _ = lbcl_run(sc, law, 0, theta0=theta0 * (1 + 2.0**-52))
    gap = np.abs(a.theta_final - b.theta_final).max() / np.abs(a.theta_final).max()
    assert gap > 1e-6

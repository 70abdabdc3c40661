"""Every shipped paper and arm scenario × law, seed 0, 100 s: the metrics stay as recorded.

``tests/data/seed0_metrics.json`` holds the metrics of the implementation before the one
control loop (its ``source`` names the commit); a change that alters any of them by more than
1e-6 relative is a change of results, not a refactor, and must say so. Every run also has a
truth residual ≤ 1e-9 rad/s².
"""

from __future__ import annotations

import json

import pytest
from conftest import REPO

from lbcl_mj.scenario import load_scenario
from lbcl_mj.study import Job, run_jobs

RECORDED = json.loads((REPO / "tests" / "data" / "seed0_metrics.json").read_text())["runs"]
SCENARIOS = sorted((REPO / "scenarios" / "paper").glob("*.toml")) + sorted(
    (REPO / "scenarios" / "arm").glob("*.toml")
)
LAWS = ("alg1", "alg2", "baseline")
EXACT = ("saturated_steps", "steps")


@pytest.fixture(scope="module")
def results():
    jobs = [Job(str(p), law, 0) for p in SCENARIOS for law in LAWS]
    names = [load_scenario(p).name for p in SCENARIOS for _ in LAWS]
    done = run_jobs(jobs, workers=2)
    return {f"{n}/{j.law}": r["metrics"] for n, j, r in zip(names, jobs, done, strict=True)}


def test_every_shipped_run_is_recorded():
    assert len(RECORDED) == len(SCENARIOS) * len(LAWS) == 24


@pytest.mark.parametrize("run", sorted(RECORDED))
def test_seed0_metrics_equal_the_recorded_ones(run, results):
    m = results[run]
    for key, value in RECORDED[run].items():
        if key in EXACT:
            assert m[key] == value, key
        else:
            assert m[key] == pytest.approx(value, rel=1e-6, abs=0), key
    assert m["truth_residual_max"] <= 1e-9 and not m["diverged"]

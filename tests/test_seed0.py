"""Every shipped scenario × law, seed 0, its full duration: the metrics stay as recorded.

``tests/data/seed0_metrics.json`` holds every scalar metric of each of these runs as computed
before the restructuring named in its ``source``; a change that alters any of them by more
than 1e-12 relative is a change of results, not a refactor, and must say so. Integers, flags
and words must be equal.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest
from conftest import REPO

from lbcl_mj.studies.jobs import Job, run_jobs

RECORDED = json.loads((REPO / "tests" / "data" / "seed0_metrics.json").read_text())["runs"]
# every scenario that shipped when the metrics were recorded (the graded-excitation family of
# scenarios/excitation/ came later; test_scenarios.py loads it, test_excitation.py runs it)
SCENARIOS = sorted(
    p for p in (REPO / "scenarios").rglob("*.toml") if f"{p.parent.name}/{p.stem}/alg1" in RECORDED
)
LAWS = ("alg1", "alg2", "baseline")
REL = 1e-12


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
        if isinstance(value, float) and not isinstance(m[key], bool):
            assert math.isclose(m[key], value, rel_tol=REL, abs_tol=0), (key, m[key], value)
        else:
            assert m[key] == value, key

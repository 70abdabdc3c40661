"""One control step, two runtimes: compiled by numba = interpreted (LBCL_MJ_NO_JIT=1), 1e-12.

The interpreted run executes the very same source as plain Python on numpy, and the plant's
forces are written from Python into ``qfrc_applied`` instead of by the native callback; the
cases cover the paper plant and the arm (M(q) input map), each activation and law, the frozen
stack (D5 off) with the other options, a gain held at its bound, a saturating run and a
diverging one.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import step_cases

TESTS = Path(__file__).resolve().parent
SKIP = {"step_wall"}  # wall-clock timing, not a result


@pytest.fixture(scope="module")
def interpreted(tmp_path_factory):
    folder = tmp_path_factory.mktemp("interpreted")
    base = str(folder / "cases")
    env = dict(os.environ, LBCL_MJ_NO_JIT="1")
    subprocess.run(
        [sys.executable, str(TESTS / "step_cases.py"), base],
        cwd=folder,
        env=env,
        check=True,
        capture_output=True,
        text=True,
    )
    return np.load(base + ".npz"), json.loads(Path(base + ".json").read_text())


@pytest.fixture(scope="module")
def compiled(tmp_path_factory):
    return step_cases.run_all(tmp_path_factory.mktemp("compiled"))


@pytest.mark.parametrize("name", step_cases.NAMES)
def test_compiled_step_equals_the_interpreted_step(name, interpreted, compiled):
    arrays, metrics = interpreted
    fast = compiled[name]
    assert fast.metrics["steps"] == metrics[name]["steps"] > 0
    for key in fast.series.keys() - SKIP:
        np.testing.assert_allclose(
            fast.series[key], arrays[f"{name}/{key}"], rtol=0, atol=1e-12, err_msg=key
        )
    np.testing.assert_allclose(fast.theta_final, arrays[f"{name}/theta_final"], rtol=0, atol=1e-12)
    for key in ("saturated_steps", "diverged", "divergence_reason", "stack_rank_max"):
        assert fast.metrics[key] == metrics[name][key], key


def test_the_cases_reach_the_branches_they_are_named_for(compiled):
    """Guards the test above: each case really saturates, diverges or uses the stack."""
    assert compiled["arm_saturating"].metrics["saturated_steps"] >= 5
    assert "sim.max_state" in compiled["paper_diverging"].reason
    assert compiled["paper_diverging_to_a_mujoco_warning"].reason.startswith("mjWARN_")
    for name in ("paper_alg1_tanh", "paper_alg2_sigmoid", "arm_alg1", "paper_gain_at_bound"):
        r = compiled[name]
        assert r.metrics["stack_rank_max"] > 0 and not r.diverged, name
        # 150 samples from t_Δ = 0.5 s; a step sees the snapshot of the last refresh (every 5)
        assert np.nanmax(r.series["stack_n"]) == 145, name
    held = compiled["paper_gain_at_bound"].series["gamma_eig_min"]
    assert np.nanmin(held) == pytest.approx(0.05, rel=0.2)  # Γ reached its lower bound
    assert np.isnan(compiled["paper_baseline_swish"].series["stack_lambda_min"]).all()

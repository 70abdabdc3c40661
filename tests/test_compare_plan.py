"""The comparison's plan: the dither-off pair (Algorithm 1 and the baseline with γ3 = 0) is run
only when the baseline's weight change lies along the dither's direction 1_ρ."""

from __future__ import annotations

import numpy as np
from conftest import REPO

from lbcl_mj.laws import BASELINE
from lbcl_mj.scenario import load_scenario
from lbcl_mj.sim import build, initial_theta
from lbcl_mj.studies.compare import ALIGNED, Plan

SCENARIO = str(REPO / "scenarios/paper/f1_circular.toml")
SEEDS = [0, 1]


def _then_baselines(change, dither_off: bool = False) -> tuple[Plan, list]:
    """A plan whose baseline runs end at θ̂(0) + change(seed, θ̂(0)); the follow-ups."""
    sc = load_scenario(SCENARIO)
    with build(sc) as setup:
        plan = Plan(SCENARIO, sc, SEEDS, ("alg1", BASELINE, "rbf_cl"), None, setup, dither_off)
        new = []
        for i, job in enumerate(plan.first()):
            if job in plan.runs and job.law == BASELINE:
                theta0 = initial_theta(sc, setup.net, job.seed)
                new += plan.then(i, {"theta_final": theta0 + change(job.seed, theta0)})
    return plan, new


def test_a_drift_along_the_dither_reruns_the_pair_without_it():
    plan, new = _then_baselines(lambda seed, t0: np.full_like(t0, 0.01 * (seed + 1)))
    assert min(plan.alignment) > 0.999 and "also run without it" in plan.judged
    assert {(j.law, j.seed) for j in new} == {(law, s) for law in ("alg1", BASELINE) for s in SEEDS}
    assert all(("gains.gamma3", 0.0) in j.changes for j in new)
    assert set(new) <= set(plan.dither_off)


def test_a_change_across_the_dither_does_not():
    def across(seed, t0):  # orthogonal to 1_ρ: zero sum
        d = np.random.default_rng(seed).normal(size=t0.size)
        return d - d.mean()

    plan, new = _then_baselines(across)
    assert max(plan.alignment) < 1e-12 < ALIGNED and new == []
    assert "not rerun" in plan.judged and plan.dither_off == []
    plan, new = _then_baselines(across, dither_off=True)  # --dither-off: the comparators too
    assert {(j.law, j.seed) for j in plan.dither_off} == {("rbf_cl", s) for s in SEEDS}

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


def test_with_a_tuning_a_comparator_runs_at_its_tuned_gains_only():
    """RBF-CL (not the DNN: no published gains) has one run per seed, at its tuned Γ(0); the
    paper's laws run as published and, where the tuning moved them, tuned."""
    from lbcl_mj.studies.tune import from_scenario

    sc = load_scenario(SCENARIO)
    laws = ("alg1", BASELINE, "rbf_cl")
    tuning = from_scenario(sc, laws)
    assert tuning is not None and tuning.scale["rbf_cl"] != 1.0
    with build(sc) as setup:
        plan = Plan(SCENARIO, sc, SEEDS, laws, tuning, setup, dither_off=True)
    assert plan.tuned_only == ("rbf_cl",)
    rbf = [j for j in plan.runs if j.law == "rbf_cl"]
    assert len(rbf) == len(SEEDS) and all(j.changes == tuning.changes("rbf_cl") for j in rbf)
    assert {j.law for j in plan.tuned} <= {"alg1", BASELINE}
    assert all(j.changes == plan.base for j in plan.runs if j.law != "rbf_cl")
    off = [j for j in plan.dither_off if j.law == "rbf_cl"]
    assert off and all(j.changes == (*tuning.changes("rbf_cl"), ("gains.gamma3", 0.0)) for j in off)
    every = [*plan.runs, *plan.tuned]
    metrics = {j: {"metrics": {"law": j.law, "seed": j.seed, "c": j.changes}} for j in every}
    published = {law: [metrics[j]["metrics"] for j in plan.runs if j.law == law] for law in laws}
    tuned = plan.tuned_metrics(metrics, published)
    assert tuned["rbf_cl"] == published["rbf_cl"]  # its one run is its tuned row

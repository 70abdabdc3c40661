"""`lbcl-mj stack-study`: does a history stack that keeps what excites make Algorithm 1
identify f? The two stack policies × the three laws on every paper and arm scenario.

Per scenario × policy × law, medians over seeds of: the largest λmin(ΣΦ′ᵢᵀΦ′ᵢ) of the stack
over the run, its largest rank (of ρ), the first time the FE condition λmin ≥ λ_e held (and in
how many seeds), ‖θ̂(T) − θ*‖ against both oracles — θ* fitted on Ω and the curve, and θ*_traj
fitted on the curve alone (identify/oracle.py) — and the function errors on and off the
trajectory with the two oracles' floors beside them. The oracles are the scenario's (fitted on
the window policy's scenario, cached): what any learner could know, not what this law learned.
The baseline reads no stack (γ1 = 0): its rows are the reference point, the same under both
policies. ``report/stack_study.py`` writes ``stack_study.md``, ``stack_study.json`` and
``stack_study.csv``.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from lbcl_mj import shipped
from lbcl_mj.identify.oracle import REGIONS, floors, training_set
from lbcl_mj.scenario import load_scenario
from lbcl_mj.sim import build
from lbcl_mj.studies.jobs import Job, collect, run_jobs
from lbcl_mj.studies.oracle import scenario_oracle
from lbcl_mj.studies.paper import LAWS

POLICIES = ("window", "maxmin")
COLUMNS = (
    "policy",
    "law",
    "max λmin",
    "max rank",
    "FE (seeds, first t [s])",
    "‖θ̂−θ*‖",
    "‖θ̂−θ*_traj‖",
    "on",
    "off",
    "floor θ* on / off",
    "floor θ*_traj on / off",
)


def study_scenarios() -> list[Path]:
    """Every paper and arm scenario that ships."""
    root = shipped.scenarios()
    return sorted((root / "paper").glob("*.toml")) + sorted((root / "arm").glob("*.toml"))


def plan(scenarios: list[Path], seeds: list[int]) -> list[Job]:
    return [
        Job(str(path), law, seed, changes=(("stack.policy", policy),))
        for path in scenarios
        for policy in POLICIES
        for seed in seeds
        for law in LAWS
    ]


CURVE_POINTS = 2000  # states of the reference the floors are scored on
ORACLES = ("omega", "trajectory")  # the table's names of oracle.REGIONS


def scenario_oracles(path: Path) -> tuple[dict[str, np.ndarray], dict[str, tuple[float, float]]]:
    """The scenario's (as it ships) θ* on Ω + the curve and θ*_traj on the curve alone, and
    each one's floors: (RMS ‖f − Φ(·, θ*)‖ along the reference, e_OT off it), scored as a law
    is (oracle.floors)."""
    sc = load_scenario(path)
    with build(sc) as setup:
        thetas = {
            name: scenario_oracle(sc, setup, None, region)[0].theta
            for name, region in zip(ORACLES, REGIONS, strict=True)
        }
        X, F = training_set(setup, 0, CURVE_POINTS, np.random.default_rng(0))  # the curve only
        n = setup.net.n_out
        curve = {"q": X[:, :n], "qd": X[:, n:], "f": F}
        out = {}
        for name, theta in thetas.items():
            fl = floors(setup.net, theta, curve, setup.X_ot, setup.f_ot)
            out[name] = (fl["oracle_rms_f"], fl["oracle_rms_f_offtraj"])
        return thetas, out


def per_run(res: dict[str, Any], thetas: dict[str, np.ndarray]) -> dict[str, Any]:
    """What the table needs of one run, with ‖θ̂(T) − θ*‖ for each oracle."""
    m = res["metrics"]
    out = {
        k: m[k]
        for k in (
            "stack_lambda_min_max",
            "stack_rank_max",
            "fe_time",
            "rms_f",
            "rms_f_offtraj",
            "rho",
        )
    }
    for name, theta in thetas.items():
        out[f"theta_distance_{name}"] = float(np.linalg.norm(res["theta_final"] - theta))
    return out


@dataclass(frozen=True, kw_only=True)
class StackStudy:
    seeds: list[int]
    scenarios: list[Path]
    rows: dict[tuple[str, str, str], list[dict[str, Any]]]  # (scenario, policy, law) → per_run
    floors: dict[str, dict[str, tuple[float, float]]]  # scenario → oracle → (on, off)


def stack_study(
    seeds: list[int],
    workers: int | None = None,
    scenarios: list[Path] | None = None,
    progress=None,
) -> StackStudy:
    scenarios = scenarios or study_scenarios()
    fits = {str(p): scenario_oracles(p) for p in scenarios}
    jobs = plan(scenarios, seeds)
    results = run_jobs(jobs, workers, progress)
    rows = collect(
        jobs,
        results,
        lambda j: (j.scenario, dict(j.changes)["stack.policy"], j.law),
        lambda r: per_run(r, fits[r["job"].scenario][0]),
    )
    return StackStudy(
        seeds=seeds,
        scenarios=scenarios,
        rows=rows,
        floors={name: fit[1] for name, fit in fits.items()},
    )

"""`lbcl-mj stack-study`: does a history stack that keeps what excites make Algorithm 1
identify f? The two stack policies × the three laws on every paper and arm scenario.

Per scenario × policy × law, medians over seeds of: the largest λmin(ΣΦ′ᵢᵀΦ′ᵢ) of the stack
over the run, its largest rank (of ρ), the first time the FE condition λmin ≥ λ_e held (and in
how many seeds, with a Wilson interval), the function-space distance mean ‖Φ(·, θ̂(T)) −
Φ(·, θ*)‖ over Ω to both oracles — θ* fitted on Ω and the curve, and θ*_traj, the best fit to
the curve alone (identify/oracle.py) — the function errors on and off the trajectory with the
two oracles' scores beside them, and maxmin's improvement over the window, paired by seed,
with a bootstrap interval. The oracles are the scenario's (fitted on the window policy's
scenario, cached): what the data could tell, not what this law learned.
The baseline reads no stack (γ1 = 0): its rows are the reference point, the same under both
policies. ``report/stack_study.py`` writes ``stack_study.md``, ``stack_study.json`` and
``stack_study.csv``.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from lbcl_mj import shipped
from lbcl_mj.identify.oracle import REGIONS, floors, training_set
from lbcl_mj.network.symmetry import aligned_distance
from lbcl_mj.scenario import load_scenario
from lbcl_mj.sim import build, offtraj_points
from lbcl_mj.studies.jobs import Job, Workers, collect, run_jobs
from lbcl_mj.studies.oracle import scenario_oracle
from lbcl_mj.studies.paper import LAWS

POLICIES = ("window", "maxmin")
COLUMNS = (
    "policy",
    "law",
    "max λmin",
    "max rank",
    "FE (seeds, first t [s])",
    "‖Φ(θ̂)−Φ(θ*)‖ on Ω",
    "‖Φ(θ̂)−Φ(θ*_traj)‖ on Ω",
    "on",
    "off",
    "floor θ* on / off",
    "θ*_traj (best fit to the curve) on / off",
    "maxmin vs window, on / off (paired, 95 % CI)",
)


def study_scenarios() -> list[Path]:
    """Every paper and arm scenario that ships."""
    root = shipped.scenarios()
    return sorted((root / "paper").glob("*.toml")) + sorted((root / "arm").glob("*.toml"))


def plan(scenarios: list[Path], seeds: list[int], base=()) -> list[Job]:
    """Every scenario × policy × seed × law; ``base``: changes of every run (``--set``)."""
    return [
        Job(str(path), law, seed, changes=(*base, ("stack.policy", policy)))
        for path in scenarios
        for policy in POLICIES
        for seed in seeds
        for law in LAWS
    ]


CURVE_POINTS = 2000  # states of the reference the floors are scored on
ORACLES = ("omega", "trajectory")  # the table's names of oracle.REGIONS


@dataclass(frozen=True, kw_only=True)
class Oracles:
    """A scenario's two oracles, their scores, and Φ of each on probe points of Ω."""

    thetas: dict[str, np.ndarray]  # ORACLES → θ*
    floors: dict[str, tuple[float, float]]  # ORACLES → (on the curve, off it)
    net: Any  # the scenario's network
    probe: np.ndarray  # (P, 2n) uniform points of Ω
    phi: dict[str, np.ndarray]  # ORACLES → Φ(probe, θ*)


PROBE_STREAM = 3  # the probe points' seed: metrics.offtraj_seed + this (setup.offtraj_points)


def scenario_oracles(path: Path, base=()) -> Oracles:
    """The scenario's (as it ships) θ* on Ω + the curve and θ*_traj on the curve alone, and
    each one's scores: (RMS ‖f − Φ(·, θ*)‖ along the reference, e_OT off it), scored as a law
    is (oracle.floors)."""
    sc = load_scenario(path, dict(base))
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
            fl = floors(setup.net, theta, curve, setup.X_ot, setup.final_f_ot)
            out[name] = (fl["oracle_rms_f"], fl["oracle_rms_f_offtraj"])
        probe = offtraj_points(sc, setup.net.n_in, sc.metrics.band_points, PROBE_STREAM)
        phi = {name: setup.net.forward(probe, theta) for name, theta in thetas.items()}
        return Oracles(thetas=thetas, floors=out, net=setup.net, probe=probe, phi=phi)


def per_run(res: dict[str, Any], oracles: Oracles) -> dict[str, Any]:
    """What the table needs of one run, with the function distance mean ‖Φ(·, θ̂(T)) −
    Φ(·, θ*)‖ over Ω to each oracle (and, for results.json, the aligned weight distance)."""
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
    phi = oracles.net.forward(oracles.probe, res["theta_final"])
    for name, theta in oracles.thetas.items():
        gap = np.linalg.norm(phi - oracles.phi[name], axis=1)
        out[f"function_distance_{name}"] = float(gap.mean())
        out[f"theta_distance_aligned_{name}"] = aligned_distance(
            oracles.net, res["theta_final"], theta
        )
    return out


@dataclass(frozen=True, kw_only=True)
class StackStudy:
    seeds: list[int]
    scenarios: list[Path]
    rows: dict[tuple[str, str, str], list[dict[str, Any]]]  # (scenario, policy, law) → per_run
    floors: dict[str, dict[str, tuple[float, float]]]  # scenario → oracle → (on, off)


def stack_study(
    seeds: list[int],
    workers: Workers = None,
    scenarios: list[Path] | None = None,
    progress=None,
    changes: Mapping[str, Any] | None = None,
) -> StackStudy:
    """Every policy × law × seed on every scenario, and their oracles; ``changes``: scenario
    keys set for every run and oracle (``--set``, ``--duration``)."""
    scenarios = scenarios or study_scenarios()
    base = tuple((changes or {}).items())
    fits = {}
    for i, p in enumerate(scenarios, 1):
        if progress is not None:
            progress(i, len(scenarios), f"oracles θ*, θ*_traj of {Path(p).stem}")
        fits[str(p)] = scenario_oracles(p, base)
    jobs = plan(scenarios, seeds, base)
    results = run_jobs(jobs, workers, progress)
    rows = collect(
        jobs,
        results,
        lambda j: (j.scenario, dict(j.changes)["stack.policy"], j.law),
        lambda r: per_run(r, fits[r["job"].scenario]),
    )
    return StackStudy(
        seeds=seeds,
        scenarios=scenarios,
        rows=rows,
        floors={name: fit.floors for name, fit in fits.items()},
    )

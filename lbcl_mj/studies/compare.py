"""The comparison study (``lbcl-mj compare``): every law on one scenario from the same θ̂(0)
per seed, the oracles θ* and θ*_traj beside them, and the rigid-body comparator on an arm.

Returns a :class:`Comparison` — numbers only; ``report/compare.py`` writes it (report.md,
results.json/csv, figures, recording). The laws are the registered ones
(``laws/family.py``), or the ones asked for. With K > 1 seeds the report's cells are
median [IQR] over seeds and improvements are medians of per-seed paired improvements.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from threadpoolctl import threadpool_limits

from lbcl_mj.identify.bands import BandSet, band_metrics, bands_of, function_distance
from lbcl_mj.identify.oracle import floors
from lbcl_mj.identify.rls import regressors, rls_comparator
from lbcl_mj.laws import BASELINE, law_names
from lbcl_mj.network.symmetry import aligned_distance
from lbcl_mj.phases import Phases
from lbcl_mj.runs import warm_up
from lbcl_mj.scenario import Scenario, load_scenario
from lbcl_mj.sim import Setup, build, initial_theta
from lbcl_mj.studies.jobs import Job, collect, run_jobs
from lbcl_mj.studies.oracle import LAWS as WARM_LAWS
from lbcl_mj.studies.oracle import scenario_oracle

Array = np.ndarray


@dataclass(frozen=True, kw_only=True)
class Comparison:
    """What a comparison found."""

    scenario: Scenario
    seeds: list[int]
    laws: tuple[str, ...]
    runs: dict[str, list[dict[str, Any]]]  # law → metrics per seed, in seed order
    series: dict[str, dict[str, Array]]  # law → the first seed's series
    oracle: dict[str, Any]  # θ*, θ*_traj, their floors, the comparator (oracle_summary)
    truth_residual_max: float  # over every step of every run [rad/s²]
    fair: dict[str, dict[str, list[dict[str, Any]]]]  # variant → law → metrics per seed
    dither_alignment: list[float]  # per seed: the baseline's Δθ̂ against the dither's 1_ρ


def compare(
    scenario: str | Path,
    seeds: list[int],
    workers: int | None = None,
    progress=None,
    phases: Phases | None = None,
    laws: tuple[str, ...] | None = None,
    changes: Mapping[str, Any] | None = None,
) -> Comparison:
    """Run the laws × seeds on one scenario (``changes``: dotted keys set as if the file said
    so, ``--set``); every phase (start, runs, oracle, comparator) announced and timed on
    ``phases``."""
    sc, ph = load_scenario(scenario, changes), phases or Phases()
    base = sc.changes
    laws = tuple(laws or law_names())
    if BASELINE not in laws:
        laws = (*laws, BASELINE)  # every improvement is against it
    jobs = [
        Job(str(scenario), law, s, keep_series=(s == seeds[0]), changes=base)
        for s in seeds
        for law in laws
    ]
    with threadpool_limits(limits=1, user_api="blas"):  # small matrices; see studies/oracle.py
        with ph("start", "loading the compiled control step (compiling it the first time)"):
            warm_up(sc)
        plural = "s" * (len(seeds) > 1)
        with ph("runs", f"{len(jobs)} runs ({len(laws)} laws × {len(seeds)} seed{plural})"):
            results = run_jobs(jobs, workers, progress)
        runs = collect(jobs, results, _law)
        series = _one(jobs, results, lambda r: r["series"], lambda j, r: "series" in r)
        first = _one(jobs, results, _theta, lambda j, r: j.seed == seeds[0])
        at_seed = _one(jobs, results, _theta, lambda j, r: j.seed == sc.seed)
        baseline = collect(jobs, results, _law, _theta, lambda j, r: j.law == BASELINE)[BASELINE]
        with build(sc) as setup:  # the one setup the oracles and the alignment need
            orc = oracle_summary(setup, series, first, at_seed, ph)
            alignment = dither_alignment(setup, seeds, baseline)
        with ph("fair", "the fair-comparison variants (dither off; the baseline at Γ's scale)"):
            fair = fair_variants(scenario, seeds, runs, workers, progress, base)
    every = [m for ms in runs.values() for m in ms]
    every += [m for variant in fair.values() for ms in variant.values() for m in ms]
    residual = max(m["truth_residual_max"] for m in every)
    return Comparison(
        scenario=sc,
        seeds=list(seeds),
        laws=laws,
        runs={law: runs[law] for law in laws},
        series={law: series[law] for law in laws},
        oracle=orc,
        truth_residual_max=residual,
        fair=fair,
        dither_alignment=alignment,
    )


DITHER_OFF = "dither off (γ3 = 0)"
MATCHED = "baseline with Γ ≡ Algorithm 1's final Γ scale (β = 0)"


def fair_variants(
    scenario, seeds: list[int], runs, workers, progress, base: tuple = ()
) -> dict[str, Any]:
    """The variants a reader needs to judge the headline improvement: Algorithm 1 and the
    baseline with the dither off (γ3 = 0); and the baseline with its gain held, Γ ≡ s·I
    (Γ(0) = s·I, β = 0), s = √(λmin λmax) of Algorithm 1's Γ at the end of the same seed — the
    gain scale Algorithm 1 ended with, so that the comparison is not one of step sizes."""
    off = (*base, ("gains.gamma3", 0.0))
    jobs = [Job(str(scenario), law, s, changes=off) for s in seeds for law in ("alg1", BASELINE)]
    labels = [DITHER_OFF] * len(jobs)
    if "alg1" in runs:
        for s, m in zip(seeds, runs["alg1"], strict=True):
            scale = float(np.sqrt(m["gamma_eig_min_final"] * m["gamma_eig_max_final"]))
            held = (*base, ("gains.Gamma0", scale), ("gains.beta", 0.0))
            jobs.append(Job(str(scenario), BASELINE, s, changes=held))
            labels.append(MATCHED)
    results = run_jobs(jobs, workers, progress)
    label_of = dict(zip(jobs, labels, strict=True))
    grouped = collect(jobs, results, lambda j: (label_of[j], j.law))
    out: dict[str, dict[str, list]] = {}
    for (label, law), ms in grouped.items():
        out.setdefault(label, {})[law] = ms
    return out


def dither_alignment(setup: Setup, seeds: list[int], finals: list[Array]) -> list[float]:
    """Per seed, |cos| of the angle between the baseline's weight change θ̂(T) − θ̂(0) and the
    dither's direction 1_ρ (D2: γ3 d(t) is added to every weight alike): near 1, the baseline
    mostly drifted along the dither."""
    net, out = setup.net, []
    for seed, final in zip(seeds, finals, strict=True):
        change = final - initial_theta(setup.scenario, net, seed)
        norm = float(np.linalg.norm(change))
        out.append(abs(float(change.sum())) / (norm * np.sqrt(net.rho)) if norm else 0.0)
    return out


def _law(job: Job) -> str:
    return job.law


def _theta(result: dict[str, Any]) -> Array:
    return result["theta_final"]


def _one(jobs, results, value, where) -> dict[str, Any]:
    """Per law, the ``value`` of the one result ``where`` selects."""
    return {law: v[0] for law, v in collect(jobs, results, _law, value, where).items()}


def oracle_summary(
    setup: Setup, series: dict, first: dict, at_seed: dict, ph: Phases
) -> dict[str, Any]:
    """θ* (studies/oracle.py: cached per scenario; warm-started from the paper laws' θ̂(T) at
    the scenario's seed, ``at_seed`` when this comparison ran it) fitted on Ω and the curve,
    and the trajectory-only θ* fitted on the curve alone; their floors; ``first``: the laws'
    θ̂(T) at the first seed, for the distances ‖θ̂(T) − θ*‖."""
    sc = setup.scenario
    warm = at_seed if set(WARM_LAWS) <= set(at_seed) else None
    with ph("oracle", "θ*, the network fitted offline (on Ω and the curve; on the curve)"):
        fit, hit = scenario_oracle(sc, setup, warm)
        fit_t, hit_t = scenario_oracle(sc, setup, warm, "trajectory")
        ph.note("oracle", "from the cache" if hit and hit_t else "fitted and cached")
    bands = {law: bands_of(setup, s) for law, s in series.items()}
    per_law = {
        law: _floors(setup, fit.theta, s, first[law], bands[law]) for law, s in series.items()
    }
    per_traj = {
        law: _floors(setup, fit_t.theta, s, first[law], bands[law]) for law, s in series.items()
    }
    rls = None
    if setup.kind.rigid_body and "alg1" in series:
        with ph("comparator", "rigid-body RLS on Algorithm 1's data"):
            rls = rls_variants(setup, series["alg1"], sc.stack.t_delta)
    trajectory = {
        "theta": fit_t.theta,
        "cost": fit_t.cost,
        "rms_train": fit_t.rms_train,
        "per_law": per_traj,
        "cached": hit_t,
    }
    return {
        "rls": rls,
        "theta": fit.theta,
        "cost": fit.cost,
        "rms_train": fit.rms_train,
        "costs": fit.costs,
        "sigma": fit.sigma,
        "per_law": per_law,
        "cached": hit,
        "trajectory": trajectory,
    }


def _floors(setup: Setup, theta, series: dict, theta_final, bands: BandSet) -> dict[str, Any]:
    """Φ(·, θ*)'s errors on the run's states, off the trajectory and by distance from the
    run's data (identify/bands.py); the function distance ‖Φ(·, θ̂(T)) − Φ(·, θ*)‖ per band
    and over Ω (the identification measure); the weight distances ‖θ̂(T) − θ*‖, raw and
    aligned over the network's symmetries (network/symmetry.py)."""
    net = setup.net
    out: dict[str, Any] = floors(net, theta, series, setup.X_ot, setup.final_f_ot)
    phi_star, phi_hat = net.forward(bands.X, theta), net.forward(bands.X, theta_final)
    out.update(band_metrics(bands, phi_star, prefix="oracle_band"))
    out["function_distance"], out["function_distance_omega"] = function_distance(
        bands, phi_hat, phi_star
    )
    out["band_edges"] = list(bands.edges)
    out["theta_distance"] = float(np.linalg.norm(theta_final - theta))
    out["theta_distance_aligned"] = aligned_distance(net, theta_final, theta)
    return out


def rls_variants(setup: Setup, s: dict, t_delta: float) -> dict[str, dict]:
    """The comparator fed the observer's q̈ and the exact one, on regressors computed once."""
    n = s["q"].shape[1]
    traj = regressors(setup.final_truth, s["q"], s["qd"])
    off = regressors(setup.final_truth, setup.X_ot[:, :n], setup.X_ot[:, n:])
    return {
        kind: rls_comparator(
            setup.final_truth,
            s,
            t_delta,
            setup.X_ot,
            setup.final_f_ot,
            exact=kind == "exact",
            traj=traj,
            offtraj=off,
        )
        for kind in ("observer", "exact")
    }

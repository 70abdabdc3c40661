"""The comparison study (``lbcl-mj compare``): every law on one scenario from the same θ̂(0)
per seed, each also tuned (its Γ(0) scale chosen by the tuning protocol, studies/tune.py),
the oracles θ* and θ*_traj beside them, and the rigid-body comparator on an arm — the runs,
the fair-comparison variants, the comparator and the oracle fits on one pool, each started as
soon as what it needs is in (:class:`Plan`). The tuning comes from the scenario's [tuned]
section or the cache; a scenario with neither is tuned first, once (then cached). The
comparators whose model is not the DNN (RBF-CL, the composite on the true regressor) have no
published gains — the paper chose its gains for the DNN — and run at their tuned gains only.

Returns a :class:`Comparison` — numbers only; ``report/compare.py`` writes it (report.md,
results.json/csv, figures, recording). The laws are the registered ones
(``laws/family.py``), or the ones asked for. With K > 1 seeds the report's cells are
median [IQR] over seeds and improvements are medians of per-seed paired improvements.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from threadpoolctl import threadpool_limits

from lbcl_mj.identify.bands import BandSet, band_metrics, function_distance
from lbcl_mj.identify.oracle import REGIONS, floors
from lbcl_mj.laws import BASELINE, get_law
from lbcl_mj.network.symmetry import aligned_distance
from lbcl_mj.phases import Phases
from lbcl_mj.plant.kinds import get_kind
from lbcl_mj.runs import warm_up
from lbcl_mj.scenario import Scenario, load_scenario
from lbcl_mj.scenario.fit import box
from lbcl_mj.sim import Setup, applicable_laws, build, build_network, initial_theta
from lbcl_mj.studies.jobs import Job, Workers, collect, run_job, run_jobs
from lbcl_mj.studies.oracle import LAWS as WARM_LAWS
from lbcl_mj.studies.oracle import OracleTask, cached_oracle, fit_task
from lbcl_mj.studies.record import read_record
from lbcl_mj.studies.stats import median
from lbcl_mj.studies.store import code_hash, runner_file
from lbcl_mj.studies.tune import plan as tune_plan
from lbcl_mj.studies.tune import tune, tuned_for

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
    tuned: dict[str, list[dict[str, Any]]] = field(default_factory=dict)  # law → per seed
    # the comparators run at their tuned gains only (runs[law] is tuned[law]: Plan)
    tuned_only: tuple[str, ...] = ()
    # where the data are (:func:`data_map`): the first seed's visited states, test points,
    # bands and errors at T of the lead law (Algorithm 1 when it ran)
    data: dict[str, Any] = field(default_factory=dict)
    tuning: dict[str, Any] | None = None  # the tuning used (studies/tune.Tuning.to_dict)
    record: dict[str, Any] = field(default_factory=dict)  # the scenario's (studies/record.py)
    code: str = ""  # the hash of the code that made the runs (studies/store.code_hash)


def compare(
    scenario: str | Path,
    seeds: list[int],
    workers: Workers = None,
    progress=None,
    phases: Phases | None = None,
    laws: tuple[str, ...] | None = None,
    changes: Mapping[str, Any] | None = None,
    meanwhile=None,
    tuned: bool = True,
    dither_off: bool = False,
) -> Comparison:
    """Run the laws × seeds on one scenario (``changes``: dotted keys set as if the file said
    so, ``--set``), the fair-comparison variants, the rigid-body comparator (inside Algorithm
    1's first-seed run) and the oracle fits θ*, θ*_traj not yet cached — all on one pool, each
    started as soon as what it needs is in (:class:`Plan`); every phase announced and timed on
    ``phases``; ``meanwhile()``: the caller's own work, done while the pool runs (the CLI
    loads its report's modules); ``tuned``: also every law tuned (studies/tune.py), tuning
    the scenario first when neither its file nor the cache has the tuning; ``dither_off``:
    also every comparator with the dither off (:class:`Plan`)."""
    sc, ph = load_scenario(scenario, changes), phases or Phases()
    laws = tuple(laws or applicable_laws(sc))
    if BASELINE not in laws:
        laws = (*laws, BASELINE)  # every improvement is against it
    with threadpool_limits(limits=1, user_api="blas"):  # small matrices; see studies/oracle.py
        with ph("start", "loading the compiled control step (compiling it the first time)"):
            warm_up(sc)
        tuning = tuned_for(sc, laws) if tuned else None
        if tuned and tuning is None:
            runs = len(tune_plan(str(scenario), sc, laws))
            words = f"the scenario is not tuned yet: {runs} runs, once (then cached)"
            with ph("tuning", words, announce=True):
                tuning = tune(scenario, laws, workers, progress, changes)
        overlap = sorted(set(seeds) & set(tuning.seeds)) if tuning else []
        if overlap:
            ph.note("start", f"seeds {overlap} are tuning seeds: their tuned rows are not fair")
        # one setup: the network the baseline's dither alignment needs as its runs come in
        # (studies/compare.Plan.then), then the oracles' floors
        with build(sc) as setup:
            plan = Plan(str(scenario), sc, list(seeds), laws, tuning, setup, dither_off)
            tasks = plan.first()
            shown = None
            if progress is not None:

                def shown(i: int, n: int, job) -> None:  # the total as planned, not as queued
                    progress(i, max(n, plan.expected()), job)

            with ph("runs", plan.words()):
                results = run_jobs(tasks, workers, shown, plan.then, perform, meanwhile)
            if plan.fits:
                ph.note("runs", "θ* fitted and cached")
            if plan.judged:
                ph.note("runs", plan.judged)
            later = dict(zip(tasks, results, strict=True))  # every task's result
            jobs, results = plan.runs, [later[j] for j in plan.runs]
            runs = collect(jobs, results, _law)
            series = _one(jobs, results, lambda r: r["series"], lambda j, r: "series" in r)
            bands = _one(jobs, results, lambda r: r["bands"], lambda j, r: "series" in r)
            first = _one(jobs, results, _theta, lambda j, r: j.seed == seeds[0])
            fits = {region: plan.cached.get(region) for region in REGIONS}
            fits.update({t.region: later[t] for t in plan.fits})
            rls = next((r["rls"] for r in results if "rls" in r), None)
            with ph("scores", "the oracles' floors and distances per law"):
                orc = oracle_summary(setup, series, bands, first, fits, plan.cached, rls)
                lead = "alg1" if "alg1" in series else next(iter(series))
                data = data_map(setup, lead, series[lead], bands[lead], first[lead])
    fair = plan.fair(later)
    code = code_hash(runner_file(perform))
    tuned_runs = plan.tuned_metrics(later, runs)
    every = [m for ms in runs.values() for m in ms]
    every += [m for variant in fair.values() for ms in variant.values() for m in ms]
    every += [m for ms in tuned_runs.values() for m in ms]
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
        dither_alignment=plan.alignment,
        tuned=tuned_runs,
        tuned_only=plan.tuned_only,
        data=data,
        tuning=None if tuning is None else tuning.to_dict(),
        record=read_record(sc, None if tuning is None else dict(tuning.scale), code),
        code=code,
    )


DITHER_OFF = "dither off (γ3 = 0)"
TUNED = "each law tuned (its own Γ(0) scale, studies/tune.py)"


def perform(task: Job | OracleTask) -> Any:
    """One task of the comparison's pool: a run, or an oracle fit."""
    return fit_task(task) if isinstance(task, OracleTask) else run_job(task)


ALIGNED = 0.5  # |cos| of the baseline's Δθ̂ with 1_ρ above which the dither may be its drift


class Plan:
    """What a comparison runs, and when. First: every law × seed (Algorithm 1's first-seed run
    also runs the rigid-body comparator, on an arm), every law × seed tuned (Γ(0) at the scale
    the tuning chose; a law whose tuned scale is the published one reuses its published run)
    and, with ``dither_off``, every comparator (a law not of the paper's three) with the dither
    off (γ3 = 0) — whether the paper's dither helps a linear model is a study's result
    (excitation-study, 20 seeds), not the main job's. With a tuning, a comparator whose model
    is not the DNN (:func:`_unpublished`) runs at its tuned gains only: its one run per seed
    is both its row and its tuned row (``tuned_only``), and its dither-off variant is tuned
    too.
    Then, as results come in: once every baseline run is in, its weight change's alignment
    with the dither's direction (:func:`dither_alignment`) — above :data:`ALIGNED` (median
    over seeds) the baseline may mostly drift along the dither, and Algorithm 1 and the
    baseline are run with the dither off too, to judge the headline without it; the oracle
    fits not yet cached, warm-started from the paper laws' θ̂(T) at the scenario's seed once
    those runs are in (at once, starting from runs of its own, when this comparison does not
    run them). ``setup``: the scenario's (its network, for the alignment)."""

    def __init__(
        self,
        scenario: str,
        sc: Scenario,
        seeds: list[int],
        laws: tuple[str, ...],
        tuning=None,
        setup: Setup | None = None,
        dither_off: bool = False,
    ):
        self.scenario, self.sc, self.seeds, self.base = scenario, sc, seeds, sc.changes
        self.setup = setup
        self.order: list = []  # the tasks in the order submitted (first, then follow-ups)
        self.tuning = tuning
        # a model other than the DNN has no published gains: it runs at its tuned ones only
        self.tuned_only = tuple(law for law in laws if tuning is not None and _unpublished(law))
        rigid = get_kind(sc.plant.kind).rigid_body
        self.runs = [
            Job(
                scenario,
                law,
                s,
                keep_series=(s == seeds[0]),
                changes=self._gains(law),
                comparator=rigid and law == "alg1" and s == seeds[0],
            )
            for s in seeds
            for law in laws
        ]
        self.published = set(self.runs)
        others = [law for law in laws if not get_law(law).paper] if dither_off else []
        self.dither_off = [
            Job(scenario, law, s, changes=(*self._gains(law), ("gains.gamma3", 0.0)))
            for s in seeds
            for law in others
        ]
        # run only when the baseline's alignment asks for them (then)
        pair = [law for law in ("alg1", BASELINE) if law in laws]
        off = (*self.base, ("gains.gamma3", 0.0))
        self.judging = [Job(scenario, law, s, changes=off) for s in seeds for law in pair]
        self.finals: dict[int, Array] = {}  # seed → the baseline's θ̂(T)
        self.alignment: list[float] = []
        self.judged = ""  # what the alignment decided, in words (once every baseline run is in)
        self.tuned = [
            Job(scenario, law, s, changes=(*self.base, *tuning.changes(law)))
            for s in seeds
            for law in laws
            if tuning is not None and tuning.scale[law] != 1.0 and law not in self.tuned_only
        ]
        self.cached = {r: fit for r in REGIONS if (fit := cached_oracle(sc, r)) is not None}
        self.waiting = (
            {law: None for law in WARM_LAWS}
            if sc.seed in seeds and set(WARM_LAWS) <= set(laws)
            else {}
        )
        self.fits: list[OracleTask] = []

    def _gains(self, law: str) -> tuple[tuple[str, Any], ...]:
        """The changes of ``law``'s main run: the scenario's, at the tuned Γ(0) for a law
        that runs tuned only."""
        if law in self.tuned_only:
            return (*self.base, *self.tuning.changes(law))
        return self.base

    def first(self) -> list:
        """The tasks that need nothing, the longest first so that the pool's last jobs are
        short ones — the laws × seeds before the variants when an oracle fit waits for them —
        and any oracle fit that waits for no run."""
        variants = [*self.dither_off, *self.tuned]
        if self.waiting and any(r not in self.cached for r in REGIONS):
            runs = [*self.runs, *sorted(variants, key=_longest)]
        else:
            runs = sorted([*self.runs, *variants], key=_longest)
        self.order = [*runs, *([] if self.waiting else self._fits(None))]
        return self.order  # run_jobs appends the follow-ups to this very list

    def expected(self) -> int:
        """How many tasks this comparison will run as far as is known now: those submitted
        and the oracle fits still to come (the dither-off pair counts once decided), so a
        progress line's total does not grow as follow-ups arrive."""
        to_fit = sum(r not in self.cached for r in REGIONS)
        pending = to_fit - len(self.fits) if self.waiting else 0
        return len(self.order) + pending

    def _fits(self, warm) -> list[OracleTask]:
        new = [
            OracleTask(self.scenario, self.base, r, warm) for r in REGIONS if r not in self.cached
        ]
        self.fits += new
        return new

    def then(self, i: int, result: dict[str, Any]) -> list:
        """The follow-ups task ``i``'s result allows (pool.imap_unordered's ``then``): only the
        first tasks, the laws × seeds, allow any."""
        job, new = self.order[i], []
        if job not in self.published:
            return []
        if job.law == BASELINE:
            self.finals[job.seed] = result["theta_final"]
            if len(self.finals) == len(self.seeds):
                new += self._align()
        if job.seed == self.sc.seed and job.law in self.waiting and self.waiting[job.law] is None:
            self.waiting[job.law] = result["theta_final"]
            if all(v is not None for v in self.waiting.values()):
                new += self._fits(tuple(self.waiting.items()))
        return new

    def _align(self) -> list[Job]:
        """The alignment per seed, and the dither-off pair it asks for (if any)."""
        if self.setup is None:
            return []
        finals = [self.finals[s] for s in self.seeds]
        self.alignment = dither_alignment(self.setup, self.seeds, finals)
        aligned = median(self.alignment)
        if aligned <= ALIGNED or not self.judging:
            self.judged = (
                f"the baseline's weight change is {aligned:.0%} aligned with the dither "
                f"(≤ {ALIGNED:.0%}): Algorithm 1 and the baseline not rerun without it"
            )
            return []
        self.judged = (
            f"the baseline's weight change is {aligned:.0%} aligned with the dither "
            f"(> {ALIGNED:.0%}): Algorithm 1 and the baseline also run without it"
        )
        self.dither_off += self.judging
        return list(self.judging)

    def fair(self, results: dict) -> dict[str, dict[str, list[dict[str, Any]]]]:
        """The variants' metrics: label → law → per seed, in seed order."""
        out: dict[str, dict[str, list]] = {}
        for job in sorted(self.dither_off, key=lambda j: self.seeds.index(j.seed)):
            out.setdefault(DITHER_OFF, {}).setdefault(job.law, []).append(results[job]["metrics"])
        return out

    def tuned_metrics(self, results: dict, published: dict) -> dict[str, list[dict[str, Any]]]:
        """Every law tuned: law → metrics per seed, in seed order (the published run's where
        the tuned scale is the published one); empty without a tuning."""
        if self.tuning is None:
            return {}
        ran = {(j.law, j.seed): results[j]["metrics"] for j in self.tuned}
        laws = dict.fromkeys(j.law for j in self.runs)
        return {
            law: [ran.get((law, s)) or published[law][k] for k, s in enumerate(self.seeds)]
            for law in laws
        }

    def words(self) -> str:
        laws = len({j.law for j in self.runs})
        plural = "s" * (len(self.seeds) > 1)
        parts = [
            f"{len(self.runs)} runs ({laws} laws × {len(self.seeds)} seed{plural})",
            f"{len(self.dither_off)} dither-off variants (2 more per seed if the baseline "
            "drifts along the dither)",
            f"{len(self.tuned)} tuned runs",
        ]
        if any(j.comparator for j in self.runs):
            parts.append("the rigid-body comparator")
        todo = [r for r in REGIONS if r not in self.cached]
        parts.append(
            f"{len(todo)} oracle fit{'s' * (len(todo) != 1)}" if todo else "θ* from the cache"
        )
        return ", ".join(parts)


def _unpublished(law: str) -> bool:
    """Whether ``law`` adapts a model other than the DNN (RBF-CL, the composite on the true
    regressor): the paper's gains were chosen for the DNN, so such a comparator has no
    published gains, and a comparison with a tuning runs it at its tuned gains only."""
    return get_law(law).model != "dnn"


def _longest(job: Job) -> int:
    """Sort key: the costliest law first (stable: the plan's order within a cost)."""
    return -_cost(job.law)


def _cost(law: str) -> int:
    """A law's relative cost per step: the regressor's features are Python, the baseline
    has no stack."""
    found = get_law(law)
    return 3 if found.model == "regressor" else 2 if found.has_stack else 1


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
    setup: Setup,
    series: dict,
    bands: dict[str, BandSet],
    first: dict,
    fits: dict,
    cached: dict,
    rls: dict | None,
) -> dict[str, Any]:
    """θ* fitted on Ω and the curve and the trajectory-only θ*_traj fitted on the curve alone
    (``fits``: region → OracleFit; studies/oracle.py), their floors per law on each law's
    banded test set (``bands``, the runs' own), whether each came from the cache, and the
    rigid-body comparator's scores (``rls``, None off an arm);
    ``first``: the laws' θ̂(T) at the first seed, for the distances ‖θ̂(T) − θ*‖."""
    fit, fit_t = (fits[r] for r in REGIONS)
    models = {law: _model(setup, law) for law in series}
    per_law = {
        law: _floors(setup, fit.theta, s, first[law], bands[law], models[law])
        for law, s in series.items()
    }
    per_traj = {
        law: _floors(setup, fit_t.theta, s, first[law], bands[law], models[law])
        for law, s in series.items()
    }
    trajectory = {
        "theta": fit_t.theta,
        "cost": fit_t.cost,
        "rms_train": fit_t.rms_train,
        "per_law": per_traj,
        "cached": REGIONS[1] in cached,
    }
    return {
        "rls": rls,
        "theta": fit.theta,
        "cost": fit.cost,
        "rms_train": fit.rms_train,
        "costs": fit.costs,
        "sigma": fit.sigma,
        "per_law": per_law,
        "cached": REGIONS[0] in cached,
        "trajectory": trajectory,
    }


def data_map(setup: Setup, law: str, series: dict, bands: BandSet, theta_final) -> dict[str, Any]:
    """Where the data are, for the "where the data are" figure: ``law``'s visited states
    (K, 2n), the banded test points (P, 2n) with their band and ‖f − f̂(T)‖ (P,), Ω's box."""
    lo, hi = box(setup.scenario, 2 * setup.net.n_out)
    phi = (_model(setup, law) or setup.net).forward(bands.X, theta_final)
    return {
        "law": law,
        "visited": np.hstack([series["q"], series["qd"]]),
        "X": bands.X,
        "band": bands.band,
        "error": np.linalg.norm(bands.f - phi, axis=1),
        "edges": tuple(bands.edges),
        "lo": np.asarray(lo, dtype=float),
        "hi": np.asarray(hi, dtype=float),
    }


def _model(setup: Setup, law: str):
    """The model ``law`` adapts when it is not the DNN (None for the DNN's laws)."""
    model = get_law(law).model
    if model == "dnn":
        return None
    n = setup.net.n_out
    return build_network(setup.scenario, n, setup.truth, model)


def _floors(
    setup: Setup, theta, series: dict, theta_final, bands: BandSet, model=None
) -> dict[str, Any]:
    """Φ(·, θ*)'s errors on the run's states, off the trajectory and by distance from the
    run's data (identify/bands.py); the function distance ‖Φ(·, θ̂(T)) − Φ(·, θ*)‖ per band
    and over Ω (the identification measure) — f̂ of ``model`` when the law adapts another
    model than the DNN (the RBF comparator); the weight distances ‖θ̂(T) − θ*‖, raw and
    aligned over the network's symmetries (network/symmetry.py), for the DNN's laws only."""
    net = setup.net
    out: dict[str, Any] = floors(net, theta, series, setup.X_ot, setup.final_f_ot)
    phi_star = net.forward(bands.X, theta)
    phi_hat = (model or net).forward(bands.X, theta_final)
    out.update(band_metrics(bands, phi_star, prefix="oracle_band"))
    out["function_distance"], out["function_distance_omega"] = function_distance(
        bands, phi_hat, phi_star
    )
    out["band_edges"] = list(bands.edges)
    if model is not None:  # another model's weights: no distance to θ* to speak of
        out["theta_distance"] = out["theta_distance_aligned"] = None
        return out
    out["theta_distance"] = float(np.linalg.norm(theta_final - theta))
    out["theta_distance_aligned"] = aligned_distance(net, theta_final, theta)
    return out

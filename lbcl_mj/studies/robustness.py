"""The robustness study (``lbcl-mj robustness-study``): how do the laws degrade under the
imperfections of real sensing and actuation, and a payload change?

One scenario (the arm on the circular reference, ``scenarios/arm/circular.toml``, 100 s), one
row per perturbation level (:data:`PERTURBATIONS`: encoder resolution, velocity by
differences with and without a low-pass, position noise, sensing delay, drive delay, torque
noise, a payload at t = 50 s) plus the nominal run, each a set of dotted changes to the file
(``[sensing]``, ``[actuation]``, ``[events]``). Per row and seed: Algorithm 1 with the paper's
window stack and with the maxmin stack, Algorithm 2 and the baseline from the same θ̂(0), and
the rigid-body comparator (identify/rls.py) fed Algorithm 1's measured state, commanded τ and
Δ̂. ``report/robustness.py`` writes the tables: errors, band errors, tracking, diverged runs
(Wilson intervals), FE, recovery after the payload, each law's degradation against its own
nominal run (paired by seed) and paired bootstrap intervals on Algorithm 1's improvement.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from lbcl_mj import shipped
from lbcl_mj.studies.jobs import Job, Workers, collect, run_jobs

MAXMIN = "alg1 maxmin"  # Algorithm 1 with the maxmin stack
VARIANTS = ("alg1", MAXMIN, "alg2", "baseline")
RLS = "rls"  # the rigid-body comparator, on Algorithm 1's run


@dataclass(frozen=True)
class Perturbation:
    group: str  # what is imperfect
    level: str  # how much, in words
    changes: tuple[tuple[str, Any], ...]  # dotted scenario changes


ENCODER = (("sensing.counts", 65536),)
PERTURBATIONS = (
    Perturbation("nominal", "exact sensing, ideal drive", ()),
    Perturbation("encoder", "4 096 counts/rev", (("sensing.counts", 4096),)),
    Perturbation("encoder", "65 536 counts/rev", ENCODER),
    Perturbation(
        "velocity",
        "differences of a 65 536-count encoder",
        (*ENCODER, ("sensing.velocity", "difference")),
    ),
    Perturbation(
        "velocity",
        "the same through a 30 Hz first-order low-pass",
        (
            *ENCODER,
            ("sensing.velocity", "difference"),
            ("sensing.filter_order", 1),
            ("sensing.cutoff_hz", 30.0),
        ),
    ),
    Perturbation("position noise", "σ = 1e-4 rad", (("sensing.position_noise", 1e-4),)),
    Perturbation("position noise", "σ = 1e-3 rad", (("sensing.position_noise", 1e-3),)),
    Perturbation("sensing delay", "1 step (10 ms)", (("sensing.delay", 1),)),
    Perturbation("sensing delay", "2 steps (20 ms)", (("sensing.delay", 2),)),
    Perturbation("drive delay", "1 step (10 ms)", (("actuation.delay", 1),)),
    Perturbation("drive delay", "2 steps (20 ms)", (("actuation.delay", 2),)),
    Perturbation("torque noise", "σ = 1 % of the command", (("actuation.torque_noise", 0.01),)),
    Perturbation("torque noise", "σ = 5 % of the command", (("actuation.torque_noise", 0.05),)),
    Perturbation(
        "payload",
        "+0.5 kg at the tool, t = 50 s",
        (("events.payload_mass", 0.5), ("events.payload_time", 50.0)),
    ),
    Perturbation(
        "payload",
        "+2 kg at the tool, t = 50 s",
        (("events.payload_mass", 2.0), ("events.payload_time", 50.0)),
    ),
)


def study_scenario() -> Path:
    return shipped.scenarios() / "arm" / "circular.toml"


def row_name(p: Perturbation) -> str:
    return f"{p.group}: {p.level}"


def _variant_changes(variant: str) -> tuple[tuple[str, Any], ...]:
    return (("stack.policy", "maxmin"),) if variant == MAXMIN else ()


def plan(
    scenario: Path,
    seeds: list[int],
    rows: tuple[Perturbation, ...] = PERTURBATIONS,
    base: tuple[tuple[str, Any], ...] = (),
) -> tuple[list[Job], list[tuple[str, str]]]:
    """Jobs and, per job, (row, variant); Algorithm 1's window run also runs the comparator;
    ``base``: changes of every run (``--set``), before the row's own."""
    jobs, keys = [], []
    for p in rows:
        for seed in seeds:
            for variant in VARIANTS:
                law = "alg1" if variant == MAXMIN else variant
                changes = (*base, *p.changes, *_variant_changes(variant))
                jobs.append(
                    Job(str(scenario), law, seed, changes=changes, comparator=variant == "alg1")
                )
                keys.append((row_name(p), variant))
    return jobs, keys


@dataclass(frozen=True, kw_only=True)
class Robustness:
    seeds: list[int]
    scenario: Path
    perturbations: tuple[Perturbation, ...]
    rows: dict[tuple[str, str], list[dict[str, Any]]]  # (row, variant) → metrics per seed
    rls: dict[str, list[dict[str, float]]]  # row → the comparator's scores per seed


def robustness_study(
    seeds: list[int],
    workers: Workers = None,
    scenario: Path | None = None,
    rows: tuple[Perturbation, ...] = PERTURBATIONS,
    progress=None,
    changes: Mapping[str, Any] | None = None,
) -> Robustness:
    """Every row × variant × seed; ``changes``: scenario keys set for every run (``--set``,
    ``--duration``), before the row's own perturbation."""
    scenario = scenario or study_scenario()
    jobs, keys = plan(scenario, seeds, rows, tuple((changes or {}).items()))
    results = run_jobs(jobs, workers, progress)
    key_of = dict(zip(jobs, keys, strict=True))
    table = collect(jobs, results, key_of.__getitem__)
    rls = collect(
        jobs,
        results,
        lambda j: key_of[j][0],
        value=lambda r: r["rls"]["observer"],
        where=lambda j, r: j.comparator,
    )
    return Robustness(seeds=seeds, scenario=scenario, perturbations=rows, rows=table, rls=rls)

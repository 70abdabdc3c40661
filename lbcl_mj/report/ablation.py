"""`lbcl-mj ablation`: from the paper as printed to the paper as its authors' code runs it,
one change at a time, and a γ3 scan — which change moves which number of Tables I and II.

**Ablation.** Row 0 is ``scenarios/paper/`` (decisions D1–D6); each later row adds one change
to the row above (cumulative), in :data:`STEPS`' order: the network depth, the plant's step,
the dither's placement — row 3, these three, is ``scenarios/paper_as_run/`` — then what the
group's code does against the printed text (θ̂(0) Xavier-normal, its constant-sign d(t)), and
last the one change no evidence supports, the dither's scale γ3.

**γ3 scan.** ``scenarios/paper_as_run/`` at each γ3 of :data:`GAMMA3`: where the paper's
pattern (a baseline worse than f̂ ≡ 0; Algorithm 1 far better) appears, and what it costs in
tracking (RMS‖e‖, RMS‖u‖ against the printed γ3).

Every cell is a median over seeds (the same θ̂(0) draw for every law within a seed) and, over
the four experiments, the range "min–max"; improvements are medians of per-seed paired
improvements. Writes ``ablation.md``, ``ablation.json`` (every run's metrics) and
``ablation.csv`` (one line per row × experiment × law).
"""

from __future__ import annotations

import csv
import io
from pathlib import Path
from typing import Any

import numpy as np

from lbcl_mj import shipped
from lbcl_mj.io import write_json, write_text
from lbcl_mj.metrics import improvement
from lbcl_mj.report.cells import number, percent
from lbcl_mj.report.paper import (
    DRIFTS,
    LAWS,
    TRAJECTORIES,
    paper_improvement,
    paper_value,
    scenario_file,
)
from lbcl_mj.study import Job, run_jobs

EXPERIMENTS = tuple((d, t) for t in TRAJECTORIES for d in DRIFTS)
GAMMA3_PRINTED = 0.001
# (label, the change it adds, why)
STEPS: tuple[tuple[str, tuple[tuple[str, Any], ...], str], ...] = (
    ("paper as printed (D1–D6)", (), "scenarios/paper/"),
    ("+ four hidden layers (ρ = 34)", (("network.widths", (2, 2, 2, 2)),), "group's code"),
    ("+ plant by Euler at 10 ms", (("sim.physics_dt", 0.01),), "group's code"),
    ("+ dither inside Γ", (("dither.placement", "gamma"),), "group's code; = paper_as_run"),
    ("+ θ̂(0) Xavier-normal", (("initial.theta_init", "xavier"),), "group's code, not printed"),
    ("+ group's d(t), mean ≈ 3", (("dither.shape", "group"),), "group's code, not printed"),
    ("+ γ3 = 0.02 (20× printed)", (("gains.gamma3", 0.02),), "a fitted scale, no evidence"),
)
GAMMA3 = (0.001, 0.003, 0.01, 0.02, 0.03, 0.05)  # the scan [-]
METRICS = ("rms_e", "rms_u", "rms_f", "rms_f_offtraj", "rms_f_reference")


def cumulative(upto: int) -> tuple[tuple[str, Any], ...]:
    """The changes of ablation rows 1..``upto`` together."""
    return tuple(c for _, changes, _ in STEPS[1 : upto + 1] for c in changes)


def variants(scan: bool) -> list[tuple[str, str, tuple[tuple[str, Any], ...]]]:
    """(table, row label, changes to scenarios/paper/) of every row of both tables."""
    rows = [("ablation", label, cumulative(i)) for i, (label, _, _) in enumerate(STEPS)]
    if scan:
        as_run = cumulative(3)
        rows += [("gamma3", f"γ3 = {g:g}", (*as_run, ("gains.gamma3", g))) for g in GAMMA3]
    return rows


def plan(seeds: list[int], scan: bool) -> tuple[list[Job], list[tuple[str, str, str, str]]]:
    """Jobs and, per job, (table, row, experiment, law)."""
    folder = shipped.scenarios() / "paper"
    jobs, keys = [], []
    for table, row, changes in variants(scan):
        for drift, traj in EXPERIMENTS:
            for seed in seeds:
                for law in LAWS:
                    jobs.append(
                        Job(str(scenario_file(folder, traj, drift)), law, seed, changes=changes)
                    )
                    keys.append((table, row, f"{drift}_{traj}", law))
    return jobs, keys


def ablation(
    out: str | Path, seeds: list[int], workers: int | None = None, scan: bool = True, progress=None
) -> dict[str, Any]:
    """Run both tables and write them into ``out``."""
    jobs, keys = plan(seeds, scan)
    results = run_jobs(jobs, workers, progress)
    runs: dict[tuple[str, str, str, str], list[dict[str, Any]]] = {}
    for key, res in zip(keys, results, strict=True):
        runs.setdefault(key, []).append(res["metrics"])
    out = Path(out)
    write_json(
        out / "ablation.json",
        [
            {"table": k[0], "row": k[1], "experiment": k[2], "law": k[3], "seeds": seeds, "runs": v}
            for k, v in runs.items()
        ],
    )
    write_text(out / "ablation.csv", _csv(runs))
    text = document(runs, seeds, scan)
    write_text(out / "ablation.md", text)
    return {"runs": runs, "markdown": text}


def _cell(runs, table, row, law, metric, paired: bool = False) -> list[float]:
    """Per experiment: the median over seeds of ``metric`` (or of its paired improvement)."""
    out = []
    for drift, traj in EXPERIMENTS:
        ms = runs[table, row, f"{drift}_{traj}", law]
        if paired:
            base = runs[table, row, f"{drift}_{traj}", "baseline"]
            vals = [improvement(m[metric], b[metric]) for m, b in zip(ms, base, strict=True)]
        else:
            vals = [m[metric] for m in ms]
        out.append(float(np.nanmedian(vals)))
    return out


def _span(values: list[float], pct: bool = False) -> str:
    f = percent if pct else (lambda x: number(x, ".3g"))
    lo, hi = min(values), max(values)
    return f(lo) if f(lo) == f(hi) else f"{f(lo)}–{f(hi)}"


COLUMNS = (
    "RMS‖e‖ alg1 [rad]",
    "RMS‖u‖ alg1",
    "baseline on",
    "baseline / f̂≡0, on",
    "baseline off",
    "alg1 on",
    "alg1 vs base, on",
    "alg1 off",
    "alg1 vs base, off",
    "alg2 vs base, on",
    "alg2 vs base, off",
)


def _row(runs, table: str, row: str) -> list[str]:
    base_on = _cell(runs, table, row, "baseline", "rms_f")
    zero_on = _cell(runs, table, row, "baseline", "rms_f_reference")
    return [
        _span(_cell(runs, table, row, "alg1", "rms_e")),
        _span(_cell(runs, table, row, "alg1", "rms_u")),
        _span(base_on),
        _span([b / z for b, z in zip(base_on, zero_on, strict=True)]),
        _span(_cell(runs, table, row, "baseline", "rms_f_offtraj")),
        _span(_cell(runs, table, row, "alg1", "rms_f")),
        _span(_cell(runs, table, row, "alg1", "rms_f", True), True),
        _span(_cell(runs, table, row, "alg1", "rms_f_offtraj")),
        _span(_cell(runs, table, row, "alg1", "rms_f_offtraj", True), True),
        _span(_cell(runs, table, row, "alg2", "rms_f", True), True),
        _span(_cell(runs, table, row, "alg2", "rms_f_offtraj", True), True),
    ]


def _paper_row(runs) -> list[str]:
    """Tables I and II as printed, as the same ranges; "baseline / f̂≡0" divides the printed
    baseline by what f̂ ≡ 0 scores on our first ablation row (the paper prints no such score)."""

    def printed(law, metric):
        return [paper_value(t, d, law, metric) for d, t in EXPERIMENTS]

    def gain(law, metric):
        return [paper_improvement(t, d, law, metric) for d, t in EXPERIMENTS]

    zero = _cell(runs, "ablation", STEPS[0][0], "baseline", "rms_f_reference")
    base_on = printed("baseline", "rms_f")
    return [
        _span(printed("alg1", "rms_e")),
        _span(printed("alg1", "rms_u")),
        _span(base_on),
        _span([b / z for b, z in zip(base_on, zero, strict=True)]),
        _span(printed("baseline", "rms_f_offtraj")),
        _span(printed("alg1", "rms_f")),
        _span(gain("alg1", "rms_f"), True),
        _span(printed("alg1", "rms_f_offtraj")),
        _span(gain("alg1", "rms_f_offtraj"), True),
        _span(gain("alg2", "rms_f"), True),
        _span(gain("alg2", "rms_f_offtraj"), True),
    ]


def _table(runs, table: str, rows: list[tuple[str, str]]) -> list[str]:
    out = ["| | " + " | ".join(COLUMNS) + " |", "|---" * (len(COLUMNS) + 1) + "|"]
    for row, why in rows:
        out.append(f"| {row} ({why}) | " + " | ".join(_row(runs, table, row)) + " |")
    out.append("| **the paper, Tables I–II** | " + " | ".join(_paper_row(runs)) + " |")
    return out


def document(runs, seeds: list[int], scan: bool) -> str:
    k = len(seeds)
    head = [
        "# From the paper as printed to the paper as run",
        "",
        f"Each cell: the median over {k} seed{'s' * (k > 1)} ({seeds[0]}–{seeds[-1]}), as the "
        'range over the four experiments (f1, f2 × circular, sinusoid). "on"/"off": RMS '
        '‖f − f̂‖ along the run / RMS of e_OT(t) off it [rad/s²]; "vs base": the paired '
        'improvement over the baseline; "baseline / f̂≡0": above 1 the baseline is worse than '
        "not learning at all, as in the paper. Each ablation row adds its change to the row above.",
        "",
        "## Ablation",
        "",
    ]
    lines = head + _table(runs, "ablation", [(label, why) for label, _, why in STEPS])
    if scan:
        lines += ["", "## γ3 scan on scenarios/paper_as_run/ (γ3 = 0.001 is printed)", ""]
        lines += _table(runs, "gamma3", [(f"γ3 = {g:g}", "paper_as_run") for g in GAMMA3])
    return "\n".join(lines) + "\n"


def _csv(runs) -> str:
    buf = io.StringIO()
    w = csv.writer(buf)
    w.writerow(["table", "row", "experiment", "law", *(f"median_{m}" for m in METRICS)])
    for (table, row, exp, law), ms in runs.items():
        w.writerow(
            [
                table,
                row,
                exp,
                law,
                *(repr(float(np.nanmedian([m[k] for m in ms]))) for k in METRICS),
            ]
        )
    return buf.getvalue()

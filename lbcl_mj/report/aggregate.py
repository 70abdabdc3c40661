"""Aggregate a sweep: per scenario and law, median, IQR and a bootstrap 95 % CI of each metric
and of the paired improvement over the baseline; box plots with the paper's numbers marked.

The bootstrap resamples seeds with replacement (2 000 resamples, percentile interval of the
median) from a fixed ``default_rng(0)``, so the same results give the same intervals. The
improvement of a law in a seed is 1 − metric(law)/metric(baseline) with the same θ̂(0); it is
computed only over seeds where both runs exist.
"""

from __future__ import annotations

import csv
import io
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from lbcl_mj.io import save_figure, write_json, write_text
from lbcl_mj.metrics import improvement
from lbcl_mj.report.compare import ROWS
from lbcl_mj.report.paper import LAW_LABELS, paper_value
from lbcl_mj.report.plotting import LAW_COLORS
from lbcl_mj.report.warnings import worse_than_zero

METRICS = ("rms_e", "rms_u", "rms_f", "rms_f_offtraj", "rel_f", "rel_f_offtraj")
# in the tables only (no box plot); their bootstrap uses its own generator, so adding them
# leaves every CI of METRICS as it was
EXTRA = ("rms_f_late", "rms_f_offtraj_late", "stack_rank_max", "stack_lambda_min_max")
LABELS = {metric: label for metric, label, _ in ROWS}  # one wording with compare reports
BOOTSTRAP = 2000  # resamples


def bootstrap_ci(values: np.ndarray, rng: np.random.Generator) -> tuple[float, float]:
    """Percentile 95 % interval of the median over resampled seeds."""
    v = np.asarray(values, dtype=float)
    v = v[np.isfinite(v)]
    if len(v) < 2:
        return (float("nan"), float("nan"))
    meds = np.median(rng.choice(v, size=(BOOTSTRAP, len(v)), replace=True), axis=1)
    lo, hi = np.percentile(meds, [2.5, 97.5])
    return float(lo), float(hi)


def describe(values: list[float], rng: np.random.Generator) -> dict[str, float]:
    v = np.asarray(values, dtype=float)
    if not np.isfinite(v).any():  # no values, or none defined (e.g. the baseline's stack)
        return {"n": 0}
    q25, med, q75 = np.nanpercentile(v, [25, 50, 75])
    lo, hi = bootstrap_ci(v, rng)
    return {
        "n": len(v),
        "median": float(med),
        "q25": float(q25),
        "q75": float(q75),
        "ci95_lo": lo,
        "ci95_hi": hi,
    }


def paper_reference(
    scenario: str, law: str, metric: str, paper: frozenset = frozenset()
) -> float | None:
    """The paper's single-seed value for an unmodified paper scenario (name
    paper_<drift>_<traj>, listed in ``paper``), else None."""
    parts = scenario.split("_")
    if (
        scenario not in paper
        or len(parts) != 3
        or parts[0] != "paper"
        or metric not in ("rms_e", "rms_u", "rms_f", "rms_f_offtraj")
    ):
        return None
    return paper_value(parts[2], parts[1], law, metric)


def summarize(
    results: dict[tuple[str, str, int], dict], paper: frozenset = frozenset()
) -> list[dict[str, Any]]:
    """Rows per (scenario, law, metric): stats of the metric and of the paired improvement."""
    rng, rng_extra = np.random.default_rng(0), np.random.default_rng(1)
    rows = []
    for name in sorted({k[0] for k in results}):
        laws = sorted({k[1] for k in results if k[0] == name}, key=_law_order)
        for law in laws:
            seeds = sorted(k[2] for k in results if k[:2] == (name, law))
            for metric in METRICS + EXTRA:
                r = rng if metric in METRICS else rng_extra
                vals = [results[name, law, s].get(metric) for s in seeds]
                vals = [np.nan if v is None else v for v in vals]
                row = {
                    "scenario": name,
                    "law": law,
                    "metric": metric,
                    **describe(vals, r),
                    "paper": paper_reference(name, law, metric, paper),
                }
                paired = [s for s in seeds if (name, "baseline", s) in results]
                if law != "baseline" and paired:
                    imps = [
                        improvement(
                            results[name, law, s].get(metric),
                            results[name, "baseline", s].get(metric),
                        )
                        for s in paired
                    ]
                    row["improvement"] = describe(imps, r)
                row["diverged"] = sum(bool(results[name, law, s]["diverged"]) for s in seeds)
                row["truth_invalid"] = sum(
                    not results[name, law, s].get("truth_valid", True) for s in seeds
                )
                rows.append(row)
    return rows


def _law_order(law: str) -> int:
    return ["alg1", "alg2", "baseline"].index(law) if law in LAW_LABELS else 99


def _fmt(d: dict[str, float] | None, pct: bool = False) -> str:
    if not d or not d.get("n"):
        return "–"
    f = (lambda x: f"{100 * x:.1f} %") if pct else (lambda x: f"{x:.4g}")
    return f"{f(d['median'])} [{f(d['q25'])}, {f(d['q75'])}] CI {f(d['ci95_lo'])}–{f(d['ci95_hi'])}"


def markdown(rows: list[dict[str, Any]]) -> str:
    """One table per scenario: median [IQR] CI95 per law and metric, improvement beneath."""
    out = []
    for name in dict.fromkeys(r["scenario"] for r in rows):
        sub = [r for r in rows if r["scenario"] == name]
        laws = list(dict.fromkeys(r["law"] for r in sub))
        n = max(r["n"] for r in sub)
        out += [
            f"## {name} ({n} seeds; median [IQR] and bootstrap 95 % CI of the median)",
            "",
            "| metric | " + " | ".join(LAW_LABELS.get(lw, lw) for lw in laws) + " |",
            "|---" * (len(laws) + 1) + "|",
        ]
        for metric in METRICS + EXTRA:
            cells = {r["law"]: r for r in sub if r["metric"] == metric}
            out.append(
                f"| {LABELS[metric]} | " + " | ".join(_cell(cells[lw]) for lw in laws) + " |"
            )
            out.append(
                "| improvement over baseline | "
                + " | ".join(_fmt(cells[lw].get("improvement"), True) for lw in laws)
                + " |"
            )
        out += [
            "",
            "Diverged runs: "
            + ", ".join(f"{lw} {next(r['diverged'] for r in sub if r['law'] == lw)}" for lw in laws)
            + "; runs whose truth residual exceeds the tolerance (not a valid score): "
            + ", ".join(
                f"{lw} {next(r.get('truth_invalid', 0) for r in sub if r['law'] == lw)}"
                for lw in laws
            ),
            "",
        ]
        for lw in laws:
            rel = {r["metric"]: r.get("median") for r in sub if r["law"] == lw}
            out += [
                f"**Warning**: {w}."
                for w in worse_than_zero(LAW_LABELS.get(lw, lw), rel, "median ")
            ]
        out.append("")
    return "\n".join(out)


def _cell(r: dict[str, Any]) -> str:
    paper = "" if r.get("paper") is None else f" (paper {r['paper']:.4g})"
    return _fmt(r) + paper


def box_figures(
    results: dict[tuple[str, str, int], dict], out: str | Path, paper: frozenset = frozenset()
) -> list[Path]:
    """Per scenario: a box plot per metric, one box per law, the paper's value marked."""
    paths = []
    for name in sorted({k[0] for k in results}):
        laws = sorted({k[1] for k in results if k[0] == name}, key=_law_order)
        fig, axes = plt.subplots(2, 3, figsize=(13, 7), layout="constrained")
        for ax, metric in zip(axes.ravel(), METRICS, strict=True):
            data = [
                [results[k][metric] for k in sorted(results) if k[:2] == (name, lw)] for lw in laws
            ]
            box = ax.boxplot(data, patch_artist=True, widths=0.6)
            for patch, lw in zip(box["boxes"], laws, strict=True):
                patch.set_facecolor(LAW_COLORS.get(lw, "0.8"))
                patch.set_alpha(0.5)
            ax.set_xticks(range(1, len(laws) + 1), [LAW_LABELS.get(lw, lw) for lw in laws])
            marks = [paper_reference(name, lw, metric, paper) for lw in laws]
            if any(m is not None for m in marks):
                ax.plot(
                    [i + 1 for i, m in enumerate(marks) if m is not None],
                    [m for m in marks if m is not None],
                    "rx",
                    ms=9,
                    mew=2,
                    label="paper (1 seed)",
                )
                ax.legend(fontsize="small")
            ax.set_ylabel(LABELS[metric])
            ax.grid(alpha=0.3, axis="y")
        n = len(data[0])
        fig.suptitle(f"{name}: distribution over {n} seeds")
        path = Path(out) / f"{name}_boxplots.png"
        save_figure(fig, path)
        plt.close(fig)
        paths.append(path)
    return paths


def write_summary(
    results: dict[tuple[str, str, int], dict],
    out: str | Path,
    paper: frozenset = frozenset(),
    failures: list = (),
) -> str:
    """summary.md, summary.csv, summary.json and the box plots into ``out``; return the md.
    ``paper``: the unmodified paper scenarios (the only ones shown beside the paper's values);
    ``failures``: (job, error) of runs that raised, listed at the end."""
    out = Path(out)
    rows = summarize(results, paper)
    text = "# Sweep summary\n\n" + markdown(rows) + _failures(failures)
    write_json(out / "summary.json", rows)
    write_text(out / "summary.csv", to_csv(rows))
    figures = box_figures(results, out, paper)
    write_text(
        out / "summary.md",
        text + "\n" + "\n".join(f"![{p.stem}]({p.name})" for p in figures) + "\n",
    )
    return text


def _failures(failures: list) -> str:
    if not failures:
        return ""
    lines = [f"\n## Failed runs ({len(failures)}; rerun the same command to retry them)\n"]
    lines += [f"- {job.name} {job.law} seed {job.seed}: {error}" for job, error in failures]
    return "\n".join(lines) + "\n"


def to_csv(rows: list[dict[str, Any]]) -> str:
    keys = ("n", "median", "q25", "q75", "ci95_lo", "ci95_hi")
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(
        [
            "scenario",
            "law",
            "metric",
            *keys,
            "paper",
            *(f"improvement_{k}" for k in keys),
            "diverged",
        ]
    )
    for r in rows:
        imp = r.get("improvement") or {}
        w.writerow(
            [
                r["scenario"],
                r["law"],
                r["metric"],
                *(r.get(k, "") for k in keys),
                "" if r["paper"] is None else r["paper"],
                *(imp.get(k, "") for k in keys),
                r["diverged"],
            ]
        )
    return buf.getvalue()

"""A sweep's summary: per scenario and law, median, IQR and a bootstrap 95 % CI of each metric
and of the paired improvement over the baseline (``studies/sweep.summarize``), as markdown,
CSV and JSON, and box plots with the paper's numbers marked."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

from lbcl_mj.io import save_figure, write_json, write_text
from lbcl_mj.laws import LAWS
from lbcl_mj.report.cells import csv_text, spread
from lbcl_mj.report.compare import ROWS
from lbcl_mj.report.warnings import worse_than_zero
from lbcl_mj.studies.paper import paper_reference
from lbcl_mj.studies.sweep import EXTRA, METRICS, law_order, summarize

LABELS = {metric: label for metric, label, _ in ROWS}  # one wording with compare reports


def _label(law: str) -> str:
    return LAWS[law].label if law in LAWS else law


def _fmt(d: dict[str, float] | None, pct: bool = False) -> str:
    if not d or not d.get("n"):
        return "–"
    ci = (d["ci95_lo"], d["ci95_hi"])
    return spread(d["median"], d["q25"], d["q75"], max(d["n"], 2), pct=pct, ci=ci)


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
            "| metric | " + " | ".join(_label(lw) for lw in laws) + " |",
            "|---" * (len(laws) + 1) + "|",
        ]
        for metric in METRICS + EXTRA:
            cells = {r["law"]: r for r in sub if r["metric"] == metric}
            values = [_cell(cells[lw], metric in COUNTS) for lw in laws]
            if all(v == "–" for v in values):
                continue  # no law has it (e.g. λmin where no stack ever filled)
            out.append(f"| {LABELS[metric]} | " + " | ".join(values) + " |")
            imps = [_fmt(cells[lw].get("improvement"), True) for lw in laws]
            if any(v != "–" for v in imps):
                out.append("| improvement over baseline | " + " | ".join(imps) + " |")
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
            out += [f"**Warning**: {w}." for w in worse_than_zero(_label(lw), rel, "median ")]
        out.append("")
    return "\n".join(out)


COUNTS = frozenset({"stack_rank_max", "saturated_steps"})  # integers: no fractional medians


def _cell(r: dict[str, Any], count: bool = False) -> str:
    paper = "" if r.get("paper") is None else f" (paper {r['paper']:.4g})"
    if count and r.get("n"):  # the lower median and quartiles of whole numbers
        lo, med, hi = (math.floor(r[k]) for k in ("q25", "median", "q75"))
        return f"{med} [{lo}, {hi}]" + paper
    return _fmt(r) + paper


def box_figures(
    results: dict[tuple[str, str, int], dict], out: str | Path, paper: frozenset = frozenset()
) -> list[Path]:
    """Per scenario: a box plot per metric, one box per law, the paper's value marked."""
    paths = []
    for name in sorted({k[0] for k in results}):
        laws = sorted({k[1] for k in results if k[0] == name}, key=law_order)
        fig, axes = plt.subplots(2, 3, figsize=(13, 7), layout="constrained")
        for ax, metric in zip(axes.ravel(), METRICS, strict=True):
            data = [
                [results[k][metric] for k in sorted(results) if k[:2] == (name, lw)] for lw in laws
            ]
            box = ax.boxplot(data, patch_artist=True, widths=0.6)
            for patch, lw in zip(box["boxes"], laws, strict=True):
                patch.set_facecolor(LAWS[lw].color if lw in LAWS else "0.8")
                patch.set_alpha(0.5)
            ax.set_xticks(range(1, len(laws) + 1), [_label(lw) for lw in laws])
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
    header = [
        "scenario",
        "law",
        "metric",
        *keys,
        "paper",
        *(f"improvement_{k}" for k in keys),
        "diverged",
    ]
    lines = []
    for r in rows:
        imp = r.get("improvement") or {}
        lines.append(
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
    return csv_text(header, lines)

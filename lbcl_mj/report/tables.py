"""Render the aggregated reproduction rows as markdown, CSV and JSON (Tables I and II)."""

from __future__ import annotations

import csv
import io
from typing import Any

from lbcl_mj.report.paper import (
    DRIFTS,
    LAW_LABELS,
    LAWS,
    METRIC_LABELS,
    METRICS,
    TRAJECTORIES,
    Stat,
)

_TITLES = {
    "circular": "Table I — circular trajectory",
    "sinusoid": "Table II — sinusoidal trajectory",
}


def _num(x: float) -> str:
    return f"{x:.4g}"


def _pct(x: float) -> str:
    return f"{100 * x:.2f} %"


def _cell(stat: Stat, paper: float, fmt) -> str:
    if stat.n > 1:
        return f"{fmt(stat.median)} [{fmt(stat.q25)}, {fmt(stat.q75)}] (paper {fmt(paper)})"
    return f"{fmt(stat.median)} (paper {fmt(paper)})"


def _index(rows: list[dict[str, Any]]) -> dict[tuple[str, str, str, str], dict[str, Any]]:
    return {(r["trajectory"], r["drift"], r["law"], r["metric"]): r for r in rows}


def markdown(rows: list[dict[str, Any]]) -> str:
    """Both tables in the paper's layout, ours beside the printed values."""
    idx = _index(rows)
    seeds = rows[0]["seeds"]
    note = (
        f"Seed {seeds[0]} (θ̂(0) ~ U(−1, 1) from `default_rng({seeds[0]})`)."
        if len(seeds) == 1
        else f"Median [interquartile range] over {len(seeds)} seeds {seeds[0]}–{seeds[-1]}; "
        "improvements are medians of per-seed paired improvements."
    )
    out = []
    for traj in TRAJECTORIES:
        cols = [(law, drift) for law in LAWS for drift in DRIFTS]
        head = " | ".join(f"{LAW_LABELS[law]} {drift}" for law, drift in cols)
        out += [
            f"## {_TITLES[traj]}",
            "",
            note,
            "",
            f"| | {head} |",
            "|---" * (len(cols) + 1) + "|",
        ]
        for metric in METRICS:
            cells = [
                _cell(idx[traj, d, law, metric]["ours"], idx[traj, d, law, metric]["paper"], _num)
                for law, d in cols
            ]
            out.append(f"| {METRIC_LABELS[metric]} | " + " | ".join(cells) + " |")
            imps = []
            for law, d in cols:
                r = idx[traj, d, law, metric]
                imps.append(
                    "–"
                    if law == "baseline"
                    else _cell(r["improvement"], r["paper_improvement"], _pct)
                )
            out.append("| % improvement over baseline | " + " | ".join(imps) + " |")
        div = sum(idx[traj, d, law, METRICS[0]]["diverged_runs"] for law, d in cols)
        out += ["", f"Diverged runs in this table: {div}.", ""]
    return "\n".join(out)


def to_csv(rows: list[dict[str, Any]]) -> str:
    """Long format: one line per (trajectory, drift, law, metric)."""
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(
        [
            "trajectory",
            "drift",
            "law",
            "metric",
            "median",
            "q25",
            "q75",
            "n_seeds",
            "paper",
            "improvement_median",
            "improvement_q25",
            "improvement_q75",
            "paper_improvement",
            "diverged_runs",
        ]
    )
    for r in rows:
        o, i = r["ours"], r["improvement"]
        w.writerow(
            [
                r["trajectory"],
                r["drift"],
                r["law"],
                r["metric"],
                o.median,
                o.q25,
                o.q75,
                o.n,
                r["paper"],
                *((i.median, i.q25, i.q75) if i else ("", "", "")),
                "" if r["paper_improvement"] is None else r["paper_improvement"],
                r["diverged_runs"],
            ]
        )
    return buf.getvalue()


def to_json(rows: list[dict[str, Any]]) -> list[dict[str, Any]]:
    def stat(s: Stat | None):
        return None if s is None else {"median": s.median, "q25": s.q25, "q75": s.q75, "n": s.n}

    return [{**r, "ours": stat(r["ours"]), "improvement": stat(r["improvement"])} for r in rows]

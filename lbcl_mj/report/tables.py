"""Render the aggregated reproduction rows as markdown, CSV and JSON (Tables I and II)."""

from __future__ import annotations

import csv
import io
from typing import Any

from lbcl_mj.report.paper import DRIFTS, LAW_LABELS, LAWS, METRIC_LABELS, METRICS, TRAJECTORIES
from lbcl_mj.report.stats import Stat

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
        out.append(_reference_row(idx, traj, cols))
        div = sum(idx[traj, d, law, METRICS[0]]["diverged_runs"] for law, d in cols)
        out += ["", f"Diverged runs in this table: {div}.", ""]
    return "\n".join(out)


def summary_table(rows: list[dict[str, Any]]) -> str:
    """One compact table: a line per experiment and law, ours (paper), medians [IQR]."""
    idx = _index(rows)
    out = [
        "| experiment | law | RMS ‖e‖ [rad] | RMS ‖τ‖ [N m] | RMS ‖f − f̂‖ [N m] | vs baseline "
        "| RMS off-traj [N m] | vs baseline | f̂ ≡ 0 scores (on / off) |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for traj in TRAJECTORIES:
        for d in DRIFTS:
            for law in LAWS:
                r = {m: idx[traj, d, law, m] for m in METRICS}
                imp = {
                    m: "–"
                    if law == "baseline"
                    else _cell(r[m]["improvement"], r[m]["paper_improvement"], _pct0)
                    for m in ("rms_f", "rms_f_offtraj")
                }
                out.append(
                    f"| {d} {traj} | {law} | {_med(r['rms_e'])} | {_med(r['rms_u'])} "
                    f"| {_cell(r['rms_f']['ours'], r['rms_f']['paper'], _num3)} | {imp['rms_f']} "
                    f"| {_cell(r['rms_f_offtraj']['ours'], r['rms_f_offtraj']['paper'], _num3)} "
                    f"| {imp['rms_f_offtraj']} "
                    f"| {_num3(r['rms_f']['reference'])} "
                    f"/ {_num3(r['rms_f_offtraj']['reference'])} |"
                )
    return "\n".join(out) + "\n"


def _num3(x: float) -> str:
    return f"{x:.3g}"


def _pct0(x: float) -> str:
    return f"{100 * x:.0f} %"


def _med(r: dict[str, Any]) -> str:
    return f"{_num(r['ours'].median)} ({_num(r['paper'])})"


def _reference_row(idx, traj: str, cols) -> str:
    """What f̂ ≡ 0 would score (same for every law): the scale for the f̃ rows."""
    cells = []
    for law, d in cols:
        on = idx[traj, d, law, "rms_f"]["reference"]
        off = idx[traj, d, law, "rms_f_offtraj"]["reference"]
        cells.append(f"{_num(on)} / {_num(off)}")
    return "| f̂ ≡ 0 would score (on / off trajectory) [N m] | " + " | ".join(cells) + " |"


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
            "f_hat_zero_reference",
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
                "" if r["reference"] is None else r["reference"],
            ]
        )
    return buf.getvalue()


def to_json(rows: list[dict[str, Any]]) -> list[dict[str, Any]]:
    def stat(s: Stat | None):
        return None if s is None else {"median": s.median, "q25": s.q25, "q75": s.q75, "n": s.n}

    return [{**r, "ours": stat(r["ours"]), "improvement": stat(r["improvement"])} for r in rows]

"""The paper reproduction's output: Tables I and II as markdown, CSV and JSON, Figs 1–4 and
each experiment's comparison figures (a :class:`~lbcl_mj.studies.reproduce.Reproduction`)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from lbcl_mj.io import write_json, write_text
from lbcl_mj.laws import BASELINE, get_law
from lbcl_mj.report.cells import csv_text, number, spread
from lbcl_mj.report.figures import write_compare_figures, write_paper_figures
from lbcl_mj.scenario import load_scenario
from lbcl_mj.studies.paper import DRIFTS, LAWS, METRICS, TRAJECTORIES, scenario_file
from lbcl_mj.studies.reproduce import Reproduction
from lbcl_mj.studies.stats import Stat

METRIC_LABELS = {
    "rms_e": "RMS ‖e‖ [rad]",
    "rms_u": "RMS ‖u‖, the paper's τ [rad/s²]",
    "rms_f": "RMS ‖f − f̂‖ [rad/s²]",
    "rms_f_offtraj": "RMS ‖f(X_OT) − f̂(X_OT)‖ [rad/s²]",
}

_TITLES = {
    "circular": "Table I — circular trajectory",
    "sinusoid": "Table II — sinusoidal trajectory",
}


def write_reproduction(rep: Reproduction, out: str | Path) -> list[Path]:
    """tables.md, .csv, .json, runs.json, Figs 1–4 and the per-experiment figures in ``out``;
    the figures' paths."""
    out, changes = Path(out), dict(rep.changes)
    first = load_scenario(scenario_file(rep.folder, TRAJECTORIES[0], DRIFTS[0]), changes)
    figures = write_paper_figures(rep.series, out, rep.seeds[0], first.stack.t_delta)
    for traj in TRAJECTORIES:  # the per-scenario figures of `lbcl-mj compare`, per experiment
        for drift in DRIFTS:
            runs = {law: rep.series[traj, drift, law] for law in LAWS}
            sc = load_scenario(scenario_file(rep.folder, traj, drift), changes)
            bounds = (sc.gains.Gamma_lambda_min, sc.gains.Gamma_lambda_max)
            figures += write_compare_figures(
                runs, out / f"{drift}_{traj}", f"{drift} {traj}", sc.metrics.lambda_e, bounds
            )
    rows = rep.rows
    if rep.changes:  # other settings than the paper's: its printed values are no comparison
        rows = [{**r, "paper": None, "paper_improvement": None} for r in rows]
    write_text(out / "tables.csv", to_csv(rows))
    write_json(out / "tables.json", {"summary": rep.summary, "rows": to_json(rows)})
    write_json(
        out / "runs.json",
        [
            {"trajectory": k[0], "drift": k[1], "law": k[2], "seed": k[3], **v}
            for k, v in rep.metrics.items()
        ],
    )
    write_text(out / "tables.md", document(rows, rep.summary))
    return figures


def document(rows: list[dict[str, Any]], info: dict[str, Any]) -> str:
    seeds, changes = info["seeds"], info.get("changes") or {}
    which = (
        f"seed {seeds[0]}" if len(seeds) == 1 else f"median [IQR] over seeds {seeds[0]}–{seeds[-1]}"
    )
    printed = "the paper's printed value in parentheses"
    settings = ""
    if changes:
        printed = "not the paper's settings, so not its printed values"
        settings = (
            "Every run with "
            + ", ".join(f"`{k} = {v}`" for k, v in changes.items())
            + " (`--set`): the paper's printed values are not shown beside these numbers.\n\n"
        )
    return (
        "# Paper reproduction: Tables I and II\n\n"
        + settings
        + f"## Summary ({which}; {printed})\n\n"
        + summary_table(rows)
        + "\n"
        + markdown(rows)
        + _wins_text(info)
    )


def _wins_text(info: dict[str, Any]) -> str:
    lines = ["## Seeds where the CL law beats the baseline on RMS ‖f − f̂‖", ""]
    for key in ("alg1_beats_baseline_rms_f", "alg2_beats_baseline_rms_f"):
        law = key.split("_")[0]
        parts = [f"{exp}: {n}/{m}" for exp, (n, m) in info[key].items()]
        lines.append(f"- {law}: " + ", ".join(parts))
    return "\n".join(lines) + "\n"


def _num(x: float) -> str:
    return number(x, ".4g")


def _cell(stat: Stat, paper: float, spec: str = ".4g", pct: bool = False, digits: int = 2) -> str:
    ours = spread(stat.median, stat.q25, stat.q75, stat.n, spec, pct, digits=digits)
    if paper is None:  # no printed value to compare with (other settings, or none printed)
        return ours
    return f"{ours} (paper {spread(paper, spec=spec, pct=pct, digits=digits)})"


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
        head = " | ".join(f"{get_law(law).label} {drift}" for law, drift in cols)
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
                _cell(idx[traj, d, law, metric]["ours"], idx[traj, d, law, metric]["paper"])
                for law, d in cols
            ]
            out.append(f"| {METRIC_LABELS[metric]} | " + " | ".join(cells) + " |")
            imps = []
            for law, d in cols:
                r = idx[traj, d, law, metric]
                imps.append(
                    "–"
                    if law == BASELINE
                    else _cell(r["improvement"], r["paper_improvement"], pct=True)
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
        "| experiment | law | RMS ‖e‖ [rad] | RMS ‖u‖ (τ) [rad/s²] | RMS ‖f − f̂‖ [rad/s²] | vs "
        "baseline | RMS off-traj [rad/s²] | vs baseline | f̂ ≡ 0 scores (on / off) |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for traj in TRAJECTORIES:
        for d in DRIFTS:
            for law in LAWS:
                r = {m: idx[traj, d, law, m] for m in METRICS}
                imp = {
                    m: "–"
                    if law == BASELINE
                    else _cell(r[m]["improvement"], r[m]["paper_improvement"], pct=True, digits=0)
                    for m in ("rms_f", "rms_f_offtraj")
                }
                out.append(
                    f"| {d} {traj} | {law} | {_med(r['rms_e'])} | {_med(r['rms_u'])} "
                    f"| {_cell(r['rms_f']['ours'], r['rms_f']['paper'], '.3g')} | {imp['rms_f']} "
                    f"| {_cell(r['rms_f_offtraj']['ours'], r['rms_f_offtraj']['paper'], '.3g')} "
                    f"| {imp['rms_f_offtraj']} "
                    f"| {_num3(r['rms_f']['reference'])} "
                    f"/ {_num3(r['rms_f_offtraj']['reference'])} |"
                )
    return "\n".join(out) + "\n"


def _num3(x: float) -> str:
    return number(x, ".3g")


def _med(r: dict[str, Any]) -> str:
    if r["paper"] is None:
        return _num(r["ours"].median)
    return f"{_num(r['ours'].median)} ({_num(r['paper'])})"


def _reference_row(idx, traj: str, cols) -> str:
    """What f̂ ≡ 0 would score (same for every law): the scale for the f̃ rows."""
    cells = []
    for law, d in cols:
        on = idx[traj, d, law, "rms_f"]["reference"]
        off = idx[traj, d, law, "rms_f_offtraj"]["reference"]
        cells.append(f"{_num(on)} / {_num(off)}")
    return "| f̂ ≡ 0 would score (on / off trajectory) [rad/s²] | " + " | ".join(cells) + " |"


def to_csv(rows: list[dict[str, Any]]) -> str:
    """Long format: one line per (trajectory, drift, law, metric)."""
    header = [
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
    lines = []
    for r in rows:
        o, i = r["ours"], r["improvement"]
        lines.append(
            [
                r["trajectory"],
                r["drift"],
                r["law"],
                r["metric"],
                o.median,
                o.q25,
                o.q75,
                o.n,
                "" if r["paper"] is None else r["paper"],
                *((i.median, i.q25, i.q75) if i else ("", "", "")),
                "" if r["paper_improvement"] is None else r["paper_improvement"],
                r["diverged_runs"],
                "" if r["reference"] is None else r["reference"],
            ]
        )
    return csv_text(header, lines)


def to_json(rows: list[dict[str, Any]]) -> list[dict[str, Any]]:
    def stat(s: Stat | None):
        return None if s is None else {"median": s.median, "q25": s.q25, "q75": s.q75, "n": s.n}

    return [{**r, "ours": stat(r["ours"]), "improvement": stat(r["improvement"])} for r in rows]

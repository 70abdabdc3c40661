"""The feedback-margin map's report (``lbcl-mj margin-study``): margin.md, margin.json,
margin.csv — per k1 and delay, the loop's analytic margins beside each law's simulated
outcome (studies/margin.py)."""

from __future__ import annotations

from pathlib import Path

from lbcl_mj.io import write_json, write_text
from lbcl_mj.laws import get_law
from lbcl_mj.report.cells import csv_text, number, percent
from lbcl_mj.studies.margin import CYCLE_FLOOR, LIMIT_CYCLE, MarginMap, outcome


def _cell(o: dict) -> str:
    """One law's outcome in words: "ok ×1.02", "limit cycle 3/3 ×18, 45 % saturated", …"""
    words = []
    if o["diverged"]:
        words.append(f"diverged {o['diverged']}/{o['n']}")
    if o["limit_cycles"]:
        words.append(f"limit cycle {o['limit_cycles']}/{o['n']}")
    if not words:
        words.append("ok")
    text = " ".join(words) + f" ×{number(o['error_ratio'], '.3g')}"
    if o["saturated_share"] > 0:
        text += f", {percent(o['saturated_share'], 0)} saturated"
    return text


def outcomes(study: MarginMap) -> dict[tuple[float, int, str], dict]:
    return {
        (k1, d, law): outcome(study.runs[k1, d, law], study.runs[k1, study.delays[0], law])
        for k1 in study.k1
        for d in study.delays
        for law in study.laws
    }


def document(study: MarginMap) -> str:
    res = outcomes(study)
    k = len(study.seeds)
    labels = [get_law(law).label for law in study.laws]
    lines = [
        f"# Feedback margins: `{study.scenario}`, sensing delay × k1",
        "",
        f"{k} seed{'s' * (k > 1)} ({study.seeds[0]}–{study.seeds[-1]}). The error loop with "
        "f̂ = f is a double integrator under PD feedback, K_p = k1 α1 + 1, K_d = k1 + α1 "
        "(studies/margin.py). PM: its phase margin with the zero-order hold and the delay "
        "(continuous, τ = (d + ½)·dt); ρ: the spectral radius of the exact discrete loop "
        "(> 1: unstable) and its mode's frequency. Per law: the simulated outcome — "
        f"diverged, a limit cycle (second-half RMS ‖e‖ > {LIMIT_CYCLE:g}× the same law's "
        f"undelayed run at that k1 and > {100 * CYCLE_FLOOR:g} % of the reference's RMS size), the "
        "median ratio of second-half RMS ‖e‖ to the undelayed "
        "run's, and the median share of torque-saturated control steps.",
        "",
        "| k1 | delay [steps] | PM [°] | ρ (mode) | " + " | ".join(labels) + " |",
        "|---|---|---|---|" + "---|" * len(labels),
    ]
    for k1 in study.k1:
        for d in study.delays:
            a = study.analytic[k1, d]
            mode = f" ({number(a['mode_hz'], '.3g')} Hz)" if a["spectral_radius"] > 1 else ""
            cells = [
                f"{k1:g}",
                str(d),
                number(a["phase_margin_deg"], ".3g"),
                number(a["spectral_radius"], ".4f") + mode,
                *(_cell(res[k1, d, law]) for law in study.laws),
            ]
            lines.append("| " + " | ".join(cells) + " |")
    unstable = [(k1, d) for (k1, d), a in study.analytic.items() if a["spectral_radius"] > 1]
    broken = {(k1, d) for (k1, d, _), o in res.items() if o["diverged"] or o["limit_cycles"]}
    agree = sum((cell in broken) for cell in unstable)
    lines += [
        "",
        f"The discrete loop is unstable (ρ > 1) in {len(unstable)} of "
        f"{len(study.analytic)} cells; a law broke (diverged or a limit cycle) in {agree} of "
        f"those and in {len(broken - set(unstable))} cells the analysis calls stable.",
        "",
    ]
    return "\n".join(lines)


def write_margin(study: MarginMap, out: str | Path) -> str:
    out = Path(out)
    res = outcomes(study)
    write_json(
        out / "margin.json",
        {
            "scenario": study.scenario,
            "seeds": study.seeds,
            "cells": [
                {"k1": k1, "delay": d, **study.analytic[k1, d], "laws": {
                    law: {**res[k1, d, law], "runs": study.runs[k1, d, law]}
                    for law in study.laws
                }}
                for k1 in study.k1
                for d in study.delays
            ],
        },
    )  # fmt: skip
    header = ["k1", "delay", "phase_margin_deg", "spectral_radius", "mode_hz", "law"]
    header += ["diverged", "limit_cycles", "n", "error_ratio", "saturated_share", "rel_f"]
    rows = []
    for (k1, d, law), o in res.items():
        a = study.analytic[k1, d]
        rows.append(
            [k1, d, a["phase_margin_deg"], a["spectral_radius"], a["mode_hz"], law]
            + [o[key] for key in header[6:]]
        )
    write_text(out / "margin.csv", csv_text(header, rows))
    text = document(study)
    write_text(out / "margin.md", text)
    return text


__all__ = ["document", "write_margin"]

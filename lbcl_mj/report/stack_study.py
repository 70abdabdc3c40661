"""The stack study's report (``lbcl-mj stack-study``): a
:class:`~lbcl_mj.studies.stack_study.StackStudy` as ``stack_study.md`` (a table per scenario),
``stack_study.json`` and ``stack_study.csv``."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from lbcl_mj.io import write_json, write_text
from lbcl_mj.laws import get_law
from lbcl_mj.report.cells import count, csv_text, number, percent
from lbcl_mj.studies.paper import LAWS
from lbcl_mj.studies.stack_study import COLUMNS, POLICIES, StackStudy
from lbcl_mj.studies.stats import median, paired_improvement


def write_stack_study(study: StackStudy, out: str | Path) -> str:
    """Write the three files into ``out``; the markdown."""
    out, seeds = Path(out), study.seeds
    write_json(
        out / "stack_study.json",
        [
            {"scenario": k[0], "policy": k[1], "law": k[2], "seeds": seeds, "runs": v}
            for k, v in study.rows.items()
        ],
    )
    write_text(out / "stack_study.csv", _csv(study.rows))
    text = document(study.rows, study.floors, study.scenarios, seeds)
    write_text(out / "stack_study.md", text)
    return text


def _median(ms: list[dict[str, Any]], key: str) -> float:
    return median([m[key] for m in ms])


def _gain(ms: list[dict[str, Any]], window: list[dict[str, Any]] | None) -> str:
    """maxmin's paired improvement over the window, on / off, with bootstrap intervals."""
    if window is None:
        return "–"
    cells = []
    for key in ("rms_f", "rms_f_offtraj"):
        g = paired_improvement(
            [m[key] for m in ms], [m[key] for m in window], np.random.default_rng(0)
        )
        ci = f" ({percent(g['lo'], 0)}–{percent(g['hi'], 0)})" if g["n"] > 1 else ""
        cells.append(percent(g["median"]) + ci)
    return " / ".join(cells)


def _line(policy: str, law: str, ms: list[dict[str, Any]], fl: dict, window=None) -> str:
    fe = [m["fe_time"] for m in ms if m["fe_time"] is not None]
    fe_cell = count(len(fe), len(ms)) + (f", {np.median(fe):.3g}" if fe else "")
    stack = get_law(law).has_stack
    cells = [
        policy,
        law,
        number(_median(ms, "stack_lambda_min_max"), ".2e") if stack else "n/a",
        f"{number(_median(ms, 'stack_rank_max'), '.0f')} / {ms[0]['rho']}" if stack else "n/a",
        fe_cell if stack else "n/a",
        number(_median(ms, "function_distance_omega"), ".3g"),
        number(_median(ms, "function_distance_trajectory"), ".3g"),
        number(_median(ms, "rms_f"), ".3g"),
        number(_median(ms, "rms_f_offtraj"), ".3g"),
        " / ".join(number(x, ".3g") for x in fl["omega"]),
        " / ".join(number(x, ".3g") for x in fl["trajectory"]),
        _gain(ms, window),
    ]
    return "| " + " | ".join(cells) + " |"


def document(rows, floors_, scenarios: list[Path], seeds: list[int]) -> str:
    k = len(seeds)
    lines = [
        "# History-stack policies: window (the paper's) and maxmin",
        "",
        f'Medians over {k} seed{"s" * (k > 1)} ({seeds[0]}–{seeds[-1]}). "on" / "off": '
        "RMS ‖f − f̂‖ along the run / RMS of e_OT(t) off it [rad/s²]; θ*, θ*_traj: Φ(·, θ*) "
        "along the reference and off it (θ*_traj is the best fit to the curve, no floor off "
        "it). ‖Φ(θ̂) − Φ(θ*)‖: mean over uniform points of Ω at the end of the run, the "
        "identification measure (weight distances, aligned over the network's symmetries, "
        "are in stack_study.json). FE: seeds in which λmin ≥ λ_e held at some time (Wilson "
        "95 % interval), and the median first time. maxmin vs window: the median over seeds "
        "of the paired improvement 1 − maxmin/window, bootstrap 95 % interval. The baseline "
        "has no stack (n/a).",
        "",
    ]
    for path in scenarios:
        p = Path(path)
        lines += [
            f"## {p.parent.name}/{p.name}",
            "",
            "| " + " | ".join(COLUMNS) + " |",
            "|---" * len(COLUMNS) + "|",
        ]
        for policy in POLICIES:
            for law in LAWS:
                ms = rows[str(path), policy, law]
                window = rows[str(path), POLICIES[0], law] if policy != POLICIES[0] else None
                lines.append(_line(policy, law, ms, floors_[str(path)], window))
        lines.append("")
    return "\n".join(lines)


def _csv(rows) -> str:
    keys = (
        "stack_lambda_min_max",
        "stack_rank_max",
        "function_distance_omega",
        "function_distance_trajectory",
        "theta_distance_aligned_omega",
        "theta_distance_aligned_trajectory",
        "rms_f",
        "rms_f_offtraj",
    )
    header = ["scenario", "policy", "law", *(f"median_{k}" for k in keys)]
    lines = [
        [sc, policy, law, *(repr(_median(ms, k)) for k in keys)]
        for (sc, policy, law), ms in rows.items()
    ]
    return csv_text(header, lines)

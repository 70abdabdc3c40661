"""The ablation's report (``lbcl-mj ablation``): an :class:`~lbcl_mj.studies.ablation.Ablation`
as ``ablation.md`` (both tables, the paper's printed values as a last row), ``ablation.json``
and ``ablation.csv``."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from lbcl_mj.io import write_json, write_text
from lbcl_mj.report.cells import csv_text, number, percent
from lbcl_mj.studies.ablation import (
    EXPERIMENTS,
    GAMMA3,
    METRICS,
    STEPS,
    Ablation,
    cell,
    paired_cell,
)
from lbcl_mj.studies.paper import paper_improvement, paper_value


def write_ablation(abl: Ablation, out: str | Path) -> str:
    """Write the three files into ``out``; the markdown."""
    out = Path(out)
    write_json(
        out / "ablation.json",
        [
            {
                "table": k[0],
                "row": k[1],
                "experiment": k[2],
                "law": k[3],
                "seeds": abl.seeds,
                "runs": v,
            }
            for k, v in abl.runs.items()
        ],
    )
    write_text(out / "ablation.csv", _csv(abl.runs))
    text = document(abl.runs, abl.seeds, abl.scan)
    write_text(out / "ablation.md", text)
    return text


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


def _gain(runs, table: str, row: str, law: str, metric: str) -> str:
    """The range over the experiments of the median paired improvement, and the envelope of
    their bootstrap 95 % intervals (none with one seed)."""
    text = _span(cell(runs, table, row, law, metric, True), True)
    ci = paired_cell(runs, table, row, law, metric)
    if min(c["n"] for c in ci) < 2:
        return text
    lo, hi = min(c["lo"] for c in ci), max(c["hi"] for c in ci)
    return f"{text} (CI {percent(lo, 0)}–{percent(hi, 0)})"


def _row(runs, table: str, row: str) -> list[str]:
    base_on = cell(runs, table, row, "baseline", "rms_f")
    zero_on = cell(runs, table, row, "baseline", "rms_f_reference")
    return [
        _span(cell(runs, table, row, "alg1", "rms_e")),
        _span(cell(runs, table, row, "alg1", "rms_u")),
        _span(base_on),
        _span([b / z for b, z in zip(base_on, zero_on, strict=True)]),
        _span(cell(runs, table, row, "baseline", "rms_f_offtraj")),
        _span(cell(runs, table, row, "alg1", "rms_f")),
        _gain(runs, table, row, "alg1", "rms_f"),
        _span(cell(runs, table, row, "alg1", "rms_f_offtraj")),
        _gain(runs, table, row, "alg1", "rms_f_offtraj"),
        _gain(runs, table, row, "alg2", "rms_f"),
        _gain(runs, table, row, "alg2", "rms_f_offtraj"),
    ]


def _paper_row(runs) -> list[str]:
    """Tables I and II as printed, as the same ranges; "baseline / f̂≡0" divides the printed
    baseline by what f̂ ≡ 0 scores on our first ablation row (the paper prints no such score)."""

    def printed(law, metric):
        return [paper_value(t, d, law, metric) for d, t in EXPERIMENTS]

    def gain(law, metric):
        return [paper_improvement(t, d, law, metric) for d, t in EXPERIMENTS]

    zero = cell(runs, "ablation", STEPS[0][0], "baseline", "rms_f_reference")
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
        "improvement over the baseline (in parentheses the envelope of the four experiments' "
        'bootstrap 95 % intervals); "baseline / f̂≡0": above 1 the baseline is worse than '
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
    header = ["table", "row", "experiment", "law", *(f"median_{m}" for m in METRICS)]
    rows = [
        [table, row, exp, law, *(repr(float(np.nanmedian([m[k] for m in ms]))) for k in METRICS)]
        for (table, row, exp, law), ms in runs.items()
    ]
    return csv_text(header, rows)

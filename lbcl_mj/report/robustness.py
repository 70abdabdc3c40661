"""The robustness study's report (``lbcl-mj robustness-study``): a
:class:`~lbcl_mj.studies.robustness.Robustness` as ``robustness.md`` (errors, band errors,
tracking, diverged runs, FE, recovery, degradation against each law's nominal run, Algorithm
1's paired improvement, and the sentences saying which imperfection hurts which law most and
where each stops working), ``robustness.json`` and ``robustness.csv``."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from lbcl_mj.io import write_json, write_text
from lbcl_mj.laws import BASELINE, get_law
from lbcl_mj.report.cells import count, csv_text, number, percent, recovered
from lbcl_mj.studies.margin import CYCLE_FLOOR, LIMIT_CYCLE, limit_cycle
from lbcl_mj.studies.robustness import MAXMIN, RLS, VARIANTS, Robustness, row_name
from lbcl_mj.studies.stats import median, paired_improvement

KEYS = ("rms_f", "rms_f_offtraj", "f_band0", "f_band_omega", "rms_e", "rel_f")
WORSE = 2.0  # "stops working": diverged runs, f̂ worse than f̂ ≡ 0, or this × its nominal error


def label(variant: str) -> str:
    if variant == MAXMIN:
        return "Algorithm 1, maxmin stack"
    if variant == RLS:
        return "rigid-body RLS"
    return get_law(variant).label


def _med(ms: list[dict[str, Any]], key: str, spec: str = ".3g") -> str:
    return number(median([m[key] for m in ms]), spec)


def degradation(ms: list[dict[str, Any]], nominal: list[dict[str, Any]], key: str) -> float:
    """Median over seeds of metric(row) / metric(nominal), paired by seed."""
    r = [m[key] / b[key] for m, b in zip(ms, nominal, strict=True) if b[key] and b[key] > 0]
    return float(np.median(r)) if r else float("nan")


def _diverged(ms: list[dict[str, Any]]) -> int:
    return sum(bool(m["diverged"]) for m in ms)


def write_robustness(study: Robustness, out: str | Path) -> str:
    """Write the three files into ``out``; the markdown."""
    out = Path(out)
    write_json(
        out / "robustness.json",
        {
            "seeds": study.seeds,
            "scenario": str(study.scenario),
            "rows": [
                {"group": p.group, "level": p.level, "changes": [list(c) for c in p.changes]}
                for p in study.perturbations
            ],
            "runs": [{"row": k[0], "variant": k[1], "runs": v} for k, v in study.rows.items()],
            "rls": study.rls,
        },
    )
    header = ["row", "variant", *(f"median_{k}" for k in KEYS), "diverged", "n"]
    rows = [
        [row, v, *(repr(median([m[k] for m in ms])) for k in KEYS), _diverged(ms), len(ms)]
        for (row, v), ms in study.rows.items()
    ]
    write_text(out / "robustness.csv", csv_text(header, rows))
    text = document(study)
    write_text(out / "robustness.md", text)
    return text


def _table(study: Robustness, title: str, cell, only=lambda p: True) -> list[str]:
    cols = [*VARIANTS, RLS]
    out = [
        f"### {title}",
        "",
        "| perturbation | " + " | ".join(label(v) for v in cols) + " |",
        "|---" * (len(cols) + 1) + "|",
    ]
    for p in filter(only, study.perturbations):
        name = row_name(p)
        out.append(f"| {name} | " + " | ".join(cell(name, v) for v in cols) + " |")
    return [*out, ""]


def document(study: Robustness) -> str:
    rows, seeds = study.rows, study.seeds
    nominal = row_name(study.perturbations[0])
    k = len(seeds)

    def errors(name: str, v: str) -> str:
        ms = _of(study, name, v)
        whole = f"{_med(ms, 'rms_f')} / {_med(ms, 'rms_f_offtraj')}"
        if v != RLS:
            return whole
        return f"{whole} (2nd half {_med(ms, 'rms_f_late')} / {_med(ms, 'rms_f_offtraj_late')})"

    def bands(name: str, v: str) -> str:
        if v == RLS:
            return "n/a"
        return f"{_med(rows[name, v], 'f_band0')} / {_med(rows[name, v], 'f_band_omega')}"

    def tracking(name: str, v: str) -> str:
        return "n/a" if v == RLS else _med(rows[name, v], "rms_e", ".2e")

    def failures(name: str, v: str) -> str:
        if v == RLS:
            bad = sum(bool(m.get("diverged")) for m in study.rls[name])
            return f"comparator diverged {count(bad, len(study.rls[name]), short=True)}"
        ms, base = rows[name, v], rows[nominal, v]
        parts = [count(_diverged(ms), len(ms), short=True)]
        cycles = sum(limit_cycle(m, b) for m, b in zip(ms, base, strict=True))
        if cycles:
            parts.append(f"limit cycle {cycles}/{len(ms)}")
        sat = float(np.median([m.get("saturated_share", 0.0) for m in ms]))
        if sat > 0:
            parts.append(f"{percent(sat, 0)} saturated")
        if v != BASELINE:
            fe = sum(m["fe_time"] is not None for m in ms)
            parts.append("FE " + count(fe, len(ms), short=True))
        return "; ".join(parts)

    def recovery(name: str, v: str) -> str:
        if v == RLS:
            return "n/a"
        ms = rows[name, v]
        nothing = [m.get("event_nothing_to_recover", False) for m in ms]
        settled = recovered([m.get("event_settled_s") for m in ms], True, "settled", nothing)
        dip = recovered([m.get("event_first_dip_s") for m in ms], True, "back", nothing)
        return f"settled {settled}; first dip {dip}"

    def worse(name: str, v: str) -> str:
        return f"{degradation(_of(study, name, v), _of(study, nominal, v), _key(v)):.2f}×"

    out = [
        "# Robustness: the laws under real sensing, a real drive and a payload",
        "",
        f"Scenario `{study.scenario.name}` (the arm on the circular reference), medians over "
        f"{k} seed{'s' * (k > 1)} ({seeds[0]}–{seeds[-1]}); in every row and seed the laws "
        "start from the same θ̂(0), and every perturbation's noise has its own stream, so a row "
        "differs from the nominal one by the perturbation alone. Every error is against the "
        "true state and the true f of the moment (after the payload: the loaded arm's). The "
        "rigid-body RLS comparator is fed Algorithm 1's measured state, commanded τ and Δ̂.",
        "",
        *_table(study, "RMS ‖f − f̂‖ on / off the trajectory [rad/s²]", errors),
        *_table(
            study,
            "Error at the end of the run near the data (≤ 0.1 half-widths) / over Ω [rad/s²]",
            bands,
        ),
        *_table(study, "RMS tracking error ‖e‖ [rad]", tracking),
        *_table(
            study,
            "Diverged runs; limit cycles (second-half RMS ‖e‖ above "
            f"{LIMIT_CYCLE:g}× the nominal run's and above {100 * CYCLE_FLOOR:g} % of the "
            "reference's RMS size, not diverged); torque-saturated control steps "
            "(median share); finite excitation reached (Wilson 95 %)",
            failures,
        ),
        *_table(
            study,
            "Recovered after the payload: settled (1-s RMS of ‖f − f̂‖ back within 20 % of its "
            "level before and staying there to the end) and the first dip within 20 % (which "
            "may not last); 1 s is the shortest the window reports",
            recovery,
            only=lambda p: any(k == "events.payload_mass" for k, _ in p.changes),
        ),
        *_table(
            study,
            "RMS ‖f − f̂‖ against the same law's nominal run (paired by seed; the RLS "
            "comparator's over the second half of the run, since its first estimates after t_Δ "
            "can be far off)",
            worse,
        ),
        *_improvements(study),
        *_verdicts(study),
    ]
    return "\n".join(out)


def _improvements(study: Robustness) -> list[str]:
    out = [
        "### Algorithm 1 over the baseline, RMS ‖f − f̂‖ (paired by seed, bootstrap 95 %)",
        "",
        "| perturbation | window stack | maxmin stack |",
        "|---|---|---|",
    ]
    for p in study.perturbations:
        name = row_name(p)
        base = [m["rms_f"] for m in study.rows[name, BASELINE]]
        cells = []
        for v in ("alg1", MAXMIN):
            g = paired_improvement(
                [m["rms_f"] for m in study.rows[name, v]], base, np.random.default_rng(0)
            )
            ci = f" ({percent(g['lo'], 0)} to {percent(g['hi'], 0)})" if g["n"] > 1 else ""
            cells.append(percent(g["median"]) + ci)
        out.append(f"| {name} | " + " | ".join(cells) + " |")
    return [*out, ""]


def stops(study: Robustness, variant: str) -> dict[str, str]:
    """Per perturbation group, the first level at which the law stops working: diverged runs,
    or a median error over WORSE × its nominal run's (said with it: whether f̂ is then worse
    than f̂ ≡ 0 — not a criterion alone, since the baseline's nominal f̂ is close to it)."""
    nominal = row_name(study.perturbations[0])
    out = {}
    for p in study.perturbations[1:]:
        if p.group in out:
            continue
        name = row_name(p)
        ms = study.rows[name, variant]
        ratio = degradation(ms, study.rows[nominal, variant], "rms_f")
        why = []
        if any(m["diverged"] for m in ms):
            why.append(f"{_diverged(ms)}/{len(ms)} diverged")
        if ratio > WORSE:
            why.append(f"{ratio:.1f}× its nominal error")
        if why and median([m["rel_f"] for m in ms]) >= 1.0:
            why.append("worse than f̂ ≡ 0")
        if why:
            out[p.group] = f"{p.level} ({', '.join(why)})"
    return out


def _of(study: Robustness, name: str, v: str) -> list[dict[str, Any]]:
    return study.rls[name] if v == RLS else study.rows[name, v]


def _key(v: str) -> str:
    """The error a variant's degradation is measured on (the comparator: its second half)."""
    return "rms_f_late" if v == RLS else "rms_f"


def _verdicts(study: Robustness) -> list[str]:
    nominal = row_name(study.perturbations[0])
    out = ["## What hurts which law most, and where each stops working", ""]
    for v in (*VARIANTS, RLS):

        def ratio(p, v=v) -> float:
            return degradation(_of(study, row_name(p), v), _of(study, nominal, v), _key(v))

        worst = max(study.perturbations[1:], key=ratio)
        hurt = (
            f"hurt most by {row_name(worst)} ({ratio(worst):.2f}× its nominal RMS ‖f − f̂‖)"
            if ratio(worst) > 1.0
            else "no perturbation raised its RMS ‖f − f̂‖ above its nominal run's"
        )
        if v == RLS:
            over = [row_name(p) for p in study.perturbations[1:] if ratio(p) > WORSE]
            where = "; ".join(over) or "at none of these levels"
        else:
            stop = stops(study, v)
            where = "; ".join(f"{g}: {lvl}" for g, lvl in stop.items()) or "at none of these levels"
        out.append(
            f"- **{label(v)}**: {hurt}; stops working (diverged, or > {WORSE:g}× nominal) — "
            f"{where}."
        )
    return [*out, ""]

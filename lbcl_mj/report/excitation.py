"""The excitation study's report (``lbcl-mj excitation-study``): an
:class:`~lbcl_mj.studies.excitation.Excitation` as ``excitation.md`` (per plant, a table of
excitation and improvements, and one of errors by distance from the data), ``excitation.json``
and ``excitation.csv``."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from lbcl_mj.identify.bands import labels
from lbcl_mj.io import write_json, write_text
from lbcl_mj.laws import BASELINE
from lbcl_mj.report.cells import count, csv_text, number, percent
from lbcl_mj.scenario import load_scenario
from lbcl_mj.studies.excitation import (
    EXACT,
    MAXMIN,
    OFF,
    RBF,
    TUNED,
    TUNED_LAWS,
    VARIANTS,
    Excitation,
)
from lbcl_mj.studies.stats import median, nothing_learned, paired_improvement

KEYS = (
    "coverage0",
    "coverage1",
    "stack_lambda_min_max",
    "fe_time",
    "f_band0",
    "f_band1",
    "f_band2",
    "f_band3",
    "f_band_omega",
    "rms_f",
    "rms_f_offtraj",
)


def write_excitation(study: Excitation, out: str | Path) -> str:
    """Write the three files into ``out``; the markdown."""
    out = Path(out)
    write_json(
        out / "excitation.json",
        {
            "seeds": study.seeds,
            "best_fit": study.best,
            "runs": [{"scenario": k[0], "variant": k[1], "runs": v} for k, v in study.rows.items()],
        },
    )
    header = ["scenario", "variant", *(f"median_{k}" for k in KEYS)]
    rows = [
        [Path(sc).stem, variant, *(repr(median([m[k] for m in ms])) for k in KEYS)]
        for (sc, variant), ms in study.rows.items()
    ]
    write_text(out / "excitation.csv", csv_text(header, rows))
    text = document(study)
    write_text(out / "excitation.md", text)
    return text


def _med(ms: list[dict[str, Any]], key: str, spec: str = ".3g") -> str:
    return number(median([m[key] for m in ms]), spec)


def _fe(ms: list[dict[str, Any]]) -> str:
    return count(sum(m["fe_time"] is not None for m in ms), len(ms))


def _gain(ms, base, key: str) -> str:
    g = paired_improvement([m[key] for m in ms], [b[key] for b in base], np.random.default_rng(0))
    ci = f" ({percent(g['lo'], 0)}–{percent(g['hi'], 0)})" if g["n"] > 1 else ""
    return percent(g["median"]) + ci


def _rel(ms: list[dict[str, Any]], key: str = "f_band0") -> str:
    """The median of ``key`` relative to f̂ ≡ 0's, per seed."""
    return number(median([m[key] / m[key + "_zero"] for m in ms]), ".3g")


def _none(ms: list[dict[str, Any]]) -> str:
    k, n = nothing_learned(ms)
    return f"{k}/{n}"


def comparators_table(study: Excitation, paths) -> list[str]:
    """Against the tuned baseline and the comparators, per family: near-data errors relative
    to f̂ ≡ 0 (median), Algorithm 1 tuned over the baseline tuned, the RBF comparator tuned
    and without the dither, the exact-acceleration split, the RBF stack's exact FE, and the
    seeds that learned nothing near the data."""
    rows = study.rows
    head = [
        "family",
        "near, rel.: alg1 / baseline / rbf_cl (published)",
        "… tuned",
        "alg1 tuned vs baseline tuned, near",
        "… over Ω",
        "alg1 tuned vs rbf_cl tuned, near",
        "rbf_cl γ3 = 0, near rel.",
        "alg1 exact q̈, near rel.",
        "max λmin: alg1 / rbf_cl",
        "learned nothing: alg1 / baseline / rbf_cl",
    ]
    out = ["| " + " | ".join(head) + " |", "|---" * len(head) + "|"]
    for p in paths:
        r = {v: rows[str(p), v] for v in VARIANTS}
        t = {law: r[law + TUNED] for law in TUNED_LAWS}
        cells = [
            Path(p).stem.split("_", 1)[1],
            " / ".join(_rel(r[law]) for law in TUNED_LAWS),
            " / ".join(_rel(t[law]) for law in TUNED_LAWS),
            _gain(t["alg1"], t["baseline"], "f_band0"),
            _gain(t["alg1"], t["baseline"], "f_band_omega"),
            _gain(t["alg1"], t[RBF], "f_band0"),
            _rel(r[RBF + OFF]),
            _rel(r[EXACT]),
            f"{_med(r['alg1'], 'stack_lambda_min_max', '.1e')} / "
            f"{_med(r[RBF], 'stack_lambda_min_max', '.1e')}",
            " / ".join(_none(r[law]) for law in TUNED_LAWS),
        ]
        out.append("| " + " | ".join(cells) + " |")
    return out


def document(study: Excitation) -> str:
    seeds, rows = study.seeds, study.rows
    first = next(iter(rows.values()))[0]
    names = labels((0.1, 0.3, 0.6)) if "f_band3" in first else []
    k = len(seeds)
    out = [
        "# Graded excitation: where the laws learn f, by how much of Ω the data cover",
        "",
        f"Medians over {k} seed{'s' * (k > 1)} ({seeds[0]}–{seeds[-1]}). Coverage: the fraction "
        "of Ω within 0.1 / 0.3 half-widths of the states Algorithm 1's run visited. λmin: the "
        "largest λmin(Σ Φ′ᵢᵀΦ′ᵢ) of Algorithm 1's stack over the run, with the paper's window "
        "and with maxmin; FE: seeds in which λmin ≥ λ_e held at some time (Wilson 95 % "
        "interval). Improvements: Algorithm 1 over the baseline, paired by seed, median and "
        "bootstrap 95 % interval, near the data (≤ 0.1) and over Ω, and over Ω with the dither "
        "off for both (γ3 = 0). Band errors: mean "
        "‖f − f̂‖ at the end of the run per distance band [rad/s²] "
        f"({' / '.join(names)}); the best fit θ*_traj is scored around the reference's states.",
        "",
    ]
    for plant in dict.fromkeys(Path(p).stem.split("_")[0] for p in study.scenarios):
        paths = [p for p in study.scenarios if Path(p).stem.startswith(plant + "_")]
        out += [
            f"## {load_scenario(paths[0]).description.split('; ')[-1]}",
            "",
            "| family | coverage ≤ 0.1 / 0.3 | max λmin window / maxmin | FE window | "
            "FE maxmin | Algorithm 1 vs baseline, near | … over Ω | … over Ω, dither off |",
            "|---|---|---|---|---|---|---|---|",
        ]
        for p in paths:
            a1, mm, base = (rows[str(p), v] for v in ("alg1", MAXMIN, BASELINE))
            cells = [
                Path(p).stem.split("_", 1)[1],
                f"{percent(median([m['coverage0'] for m in a1]), 0)} / "
                f"{percent(median([m['coverage1'] for m in a1]), 0)}",
                f"{_med(a1, 'stack_lambda_min_max', '.1e')} / "
                f"{_med(mm, 'stack_lambda_min_max', '.1e')}",
                _fe(a1),
                _fe(mm),
                _gain(a1, base, "f_band0"),
                _gain(a1, base, "f_band_omega"),
                _gain(rows[str(p), "alg1" + OFF], rows[str(p), BASELINE + OFF], "f_band_omega"),
            ]
            out.append("| " + " | ".join(cells) + " |")
        out += [
            "",
            "Against the tuned baseline and the comparators (near: the band ≤ 0.1, relative to "
            "f̂ ≡ 0's; tuned: each law at its own Γ(0) scale, studies/tune.py; exact q̈: the "
            "oracle with MuJoCo's acceleration in the stack; max λmin: the RBF comparator's is "
            "the exact FE quantity of a linear model; learned nothing: seeds whose near-data "
            "error is ≥ 0.9 × f̂ ≡ 0's):",
            "",
            *comparators_table(study, paths),
            "",
            "| family | " + " | ".join(VARIANTS) + " | best fit θ*_traj | f̂ ≡ 0 |",
            "|---" * (len(VARIANTS) + 3) + "|",
        ]
        for p in paths:
            bands = [f"f_band{i}" for i in range(4)]
            cells = [Path(p).stem.split("_", 1)[1]]
            cells += [" / ".join(_med(rows[str(p), v], b) for b in bands) for v in VARIANTS]
            best = study.best[str(p)]
            cells.append(" / ".join(number(best[b], ".3g") for b in bands))
            cells.append(" / ".join(_med(rows[str(p), "alg1"], b + "_zero") for b in bands))
            out.append("| " + " | ".join(cells) + " |")
        out.append("")
    return "\n".join(out)

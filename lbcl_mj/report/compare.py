"""The comparison's report (``lbcl-mj compare``): a :class:`~lbcl_mj.studies.compare.Comparison`
written into a folder.

``report.md`` (the paper's table layout — metric rows, one column per law, improvement rows —
plus the relative errors ‖f − f̂‖/‖f‖, what f̂ ≡ 0 would score, saturation and the truth
residual), ``results.json`` (every run's metrics and the aggregate), ``results.csv``, the
figures of :mod:`lbcl_mj.report.figures`, and ``recording.rrd`` (every law of the first seed).
Columns, labels and line styles come from the laws' records (``laws/family.py``).
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from lbcl_mj.identify.bands import labels as band_labels
from lbcl_mj.io import atomic_path, write_json, write_text
from lbcl_mj.laws import BASELINE, get_law
from lbcl_mj.phases import Phases
from lbcl_mj.plant import load_model
from lbcl_mj.report.cells import count, csv_text, number, percent, recovered, spread
from lbcl_mj.report.figures import band_figure, compare_figure_makers, data_figure, in_parallel
from lbcl_mj.report.html import to_html
from lbcl_mj.report.recording import levels_of, write_recording
from lbcl_mj.report.warnings import comparator_divergence, worse_than_zero
from lbcl_mj.runs import UNITS, environment
from lbcl_mj.scoring.verdict import NOT_LEARNED
from lbcl_mj.studies.compare import ALIGNED, DITHER_OFF, TUNED, Comparison
from lbcl_mj.studies.jobs import default_workers
from lbcl_mj.studies.record import MIN_SEEDS
from lbcl_mj.studies.stats import (
    NOTHING_LEARNED,
    Stat,
    law_stats,
    median,
    nothing_learned,
    paired_improvement,
)

# (metric, label, improvement row?). e_OT(t) = mean over X_OT of ‖f − f̂‖ at time t, the
# off-trajectory error of the figures; its rows are its RMS over time (D6), min and final.
ROWS = (
    ("rms_e", "RMS ‖e‖ [rad]", True),
    ("rms_e_settled", "RMS ‖e‖ after the start's transient (t ≥ 5 s) [rad]", True),
    ("rms_e_late", "RMS ‖e‖, second half of the run [rad]", True),
    ("rms_u", "RMS ‖u‖ [rad/s²]", True),
    ("rms_tau", "RMS ‖τ‖ [N m]", True),
    ("rms_f", "RMS ‖f − f̂‖ along the run [rad/s²]", True),
    ("rms_f_offtraj", "RMS of e_OT(t), off the trajectory [rad/s²]", True),
    ("rms_f_late", "RMS ‖f − f̂‖, second half of the run [rad/s²]", True),
    ("rms_f_offtraj_late", "RMS of e_OT(t), second half [rad/s²]", True),
    ("f_offtraj_min", "min over the run of e_OT(t) [rad/s²]", False),
    ("f_offtraj_min_t", "… reached at t [s]", False),
    ("f_offtraj_final", "e_OT(T), at the end [rad/s²]", False),
    ("rel_f", "relative ‖f − f̂‖ / ‖f‖ along the run", False),
    ("rel_f_offtraj", "relative e_OT / mean ‖f‖ off the trajectory", False),
    ("f_band0", "mean ‖f − f̂(T)‖ near the data (nearest band, ≤ 0.1) [rad/s²]", True),
    ("f_band3", "mean ‖f − f̂(T)‖ far from the data (farthest band, > 0.6) [rad/s²]", True),
    ("coverage1", "coverage: fraction of Ω within 0.3 of the visited states", False),
    ("rms_f_reference", "f̂ ≡ 0 would score, along the run [rad/s²]", False),
    ("offtraj_f_reference", "f̂ ≡ 0 would score, off the trajectory [rad/s²]", False),
    ("final_theta_norm", "‖θ̂(T)‖", False),
    ("stack_lambda_min_max", "max over the run of λmin(Σ Φ′ᵢᵀΦ′ᵢ) (FE: ≥ λ_e)", False),
    ("stack_rank_max", "max rank of the stack (Lemma 1 (iii): = ρ)", False),
    ("saturated_steps", "saturated control steps", False),
    ("truth_residual_max", "truth residual, max abs(q̈ − (f + u)) [rad/s²]", False),
    ("wall_s", "wall time in the loop [s] (compiling excluded)", False),
)


WORDS = {2: "two", 3: "three", 4: "four", 5: "five"}


def _fmt(stat: Stat, pct: bool = False) -> str:
    return spread(stat.median, stat.q25, stat.q75, stat.n, pct=pct)


def _label(law: str) -> str:
    return get_law(law).label


SAME = 5e-4  # |improvement| below this for every law: "no difference", no row


def table(runs: dict[str, list[dict[str, Any]]], record: dict[str, Any] | None = None) -> str:
    """Markdown table in the paper's layout: metric rows, law columns; "n/a" where a law does
    not have the quantity (the baseline's stack), "–" for the baseline's own improvement.
    ``record``: the scenario's multi-seed record (studies/record.py) — an improvement whose
    sign its seeds contradict is marked †, with the record's median beneath the table."""
    laws = list(runs)
    out = ["| | " + " | ".join(_label(law) for law in laws) + " |", "|---" * (len(laws) + 1) + "|"]
    level, contradicted = [], []
    for metric, label, with_imp in ROWS:
        stats = law_stats(runs, metric)
        out.append(f"| {label} | " + " | ".join(_fmt(stats[law][0]) for law in laws) + " |")
        imps = [stats[law][1] for law in laws if stats[law][1] is not None]
        if with_imp and imps and all(abs(i.median) < SAME for i in imps):
            level.append(label.split(" [")[0])
        elif with_imp:
            cells = []
            for law in laws:
                imp = stats[law][1]
                if imp is None:
                    cells.append("–")
                    continue
                other = _record_improvement(record, law, metric)
                flip = other is not None and min(abs(other), abs(imp.median)) >= SAME
                flip = flip and (other > 0) != (imp.median > 0)
                if flip:
                    contradicted.append(
                        f"{_label(law)}, {label.split(' [')[0]}: {percent(other)} over "
                        f"{len(record['seeds'])} seeds"
                    )
                cells.append(_fmt(imp, True) + (" †" if flip else ""))
            out.append("| % improvement over baseline | " + " | ".join(cells) + " |")
    if level:
        out += [
            "",
            "No improvement row where every law is within 0.05 % of the baseline: "
            + ", ".join(level)
            + " (no law differs from it at this precision).",
        ]
    if contradicted:
        out += [
            "",
            "† The scenario's record gives the opposite sign (median over its seeds, as "
            "published): " + "; ".join(contradicted) + ". One seed's sign is not the answer.",
        ]
    return "\n".join(out) + "\n"


def _record_improvement(record: dict[str, Any] | None, law: str, metric: str) -> float | None:
    """The record's median paired improvement of ``law`` over the baseline on ``metric``, as
    published (None when the record does not have it)."""
    published = {k: v["published"] for k, v in (record or {}).get("laws", {}).items()}
    mine, base = published.get(law), published.get(BASELINE)
    if not mine or not base or metric not in mine[0]:
        return None
    return law_stats({law: mine, BASELINE: base}, metric)[law][1].median


def to_csv(runs: dict[str, list[dict[str, Any]]]) -> str:
    header = [
        "law",
        "metric",
        "median",
        "q25",
        "q75",
        "n_seeds",
        "improvement_median",
        "improvement_q25",
        "improvement_q75",
    ]
    rows = []
    for metric, _, _ in ROWS:
        for law, (o, i) in law_stats(runs, metric).items():
            imp = (i.median, i.q25, i.q75) if i else ("", "", "")
            rows.append([law, metric, o.median, o.q25, o.q75, o.n, *imp])
    return csv_text(header, rows)


def event_marks(sc) -> list[tuple[float, str]]:
    """The scenario's events as (time [s], words) for the figures' markers: a payload, a
    disturbance's start and stop."""
    ev, out = sc.events, []
    if ev.payload_mass > 0:
        out.append((ev.payload_time, f"+{ev.payload_mass:g} kg payload"))
    if ev.disturbance != "none":
        out.append((ev.disturbance_start, f"{ev.disturbance} disturbance"))
        if ev.disturbance_stop is not None:
            out.append((ev.disturbance_stop, "disturbance off"))
    return out


def figure_makers(cmp: Comparison) -> dict[str, Callable]:
    """What draws each of the comparison's eight figures (first seed), by file stem."""
    sc = cmp.scenario
    bounds = (sc.gains.Gamma_lambda_min, sc.gains.Gamma_lambda_max)
    first = next(iter(cmp.oracle["per_law"].values()))
    floors = {
        "on": first["oracle_rms_f"],
        "off": first["oracle_rms_f_offtraj"],
        "off_zero": next(iter(cmp.runs.values()))[0]["offtraj_f_reference"],
    }
    marks = event_marks(sc)
    makers = compare_figure_makers(cmp.series, sc.name, sc.metrics.lambda_e, bounds, floors, marks)
    makers["band_errors"] = lambda: band_figure(cmp.runs, cmp.oracle, sc.name)
    if cmp.data:
        makers["where_data"] = lambda: data_figure(cmp.data, sc.name)
    return makers


FIGURES = (  # the stems of figure_makers' figures, in its order
    "tracking_error", "input", "f_vs_fhat", "function_error", "theta_norm", "excitation",
    "band_errors", "where_data",
)  # fmt: skip
# every file write_comparison writes (checked before a comparison starts)
FILES = ("report.md", "report.html", "results.json", "results.csv", "series.npz",
         "recording.rrd", *(f"{stem}.png" for stem in FIGURES))  # fmt: skip


def write_series(path: Path, cmp: Comparison) -> None:
    """The first seed's series of every law (``LAW/NAME``) and the data map's arrays
    (``data/NAME``) into one uncompressed .npz, atomically (zlib would shrink these float
    series by a quarter at fifty times the time); their units go into results.json."""
    arrays = {f"{law}/{k}": v for law, s in cmp.series.items() for k, v in s.items()}
    arrays.update({f"data/{k}": v for k, v in cmp.data.items() if isinstance(v, np.ndarray)})
    with atomic_path(path) as tmp:
        np.savez(tmp, **arrays)


def write_figures(cmp: Comparison, out: Path, workers: int = 1) -> list[Path]:
    """The comparison's eight figures (first seed) into ``out``; their paths."""
    with in_parallel(figure_makers(cmp), out, workers) as paths:
        return paths()


def write_comparison(
    cmp: Comparison,
    out: str | Path,
    record: bool = True,
    phases: Phases | None = None,
    workers: int | None = None,
) -> list[Path]:
    """Write the comparison into ``out``: the figures drawn on ``workers`` processes (default:
    one per core) while this one writes the recording and the tables (announced and timed on
    ``phases`` as one phase); the figures' paths."""
    sc, ph, out = cmp.scenario, phases or Phases(), Path(out)
    workers = default_workers() if workers is None else workers
    what = f"drawing the figures ({workers} processes)" + (
        ", writing recording.rrd meanwhile" if record else ""
    )
    with ph("figures", what), in_parallel(figure_makers(cmp), out, workers) as paths:
        if record:
            model = load_model(sc.model_path())
            write_recording(
                out / "recording.rrd",
                {law: (model, s) for law, s in cmp.series.items()},
                levels_of(sc),
                name=f"{sc.name}, seed {cmp.seeds[0]}",
                events=event_marks(sc),
            )
        write_series(out / "series.npz", cmp)
        figures = paths()
    info = {
        "scenario": sc.to_dict(),
        "seeds": cmp.seeds,
        "scenario_dir": sc.base_dir,  # what the scenario's relative paths are relative to
        "laws": list(cmp.laws),
        "tuned_only": list(cmp.tuned_only),
        "code": cmp.code,
        "series_units": UNITS,
        "data_map": {k: v for k, v in cmp.data.items() if not isinstance(v, np.ndarray)},
        "truth_residual_max": cmp.truth_residual_max,
        "truth_tolerance": sc.metrics.truth_tolerance,
        "environment": environment(),
        "oracle": cmp.oracle,
        "fair": cmp.fair,
        "tuned": cmp.tuned,
        "tuning": cmp.tuning,
        "record": cmp.record,
        "dither_alignment": cmp.dither_alignment,
        "phases_s": ph.durations,
    }
    aggregate = {m: _aggregate(cmp.runs, m) for m, _, _ in ROWS}
    write_json(out / "results.json", {**info, "aggregate": aggregate, "runs": cmp.runs})
    write_text(out / "results.csv", to_csv(cmp.runs))
    md = _report(cmp, figures, record)
    write_text(out / "report.md", md)
    write_text(out / "report.html", to_html(md, out, f"{sc.name}: lbcl-mj compare"))
    return figures


def _warnings(runs: dict[str, list[dict[str, Any]]]) -> list[str]:
    """A paragraph per law whose (median) f̂ scores worse than f̂ ≡ 0."""
    out = []
    for law, ms in runs.items():
        rel = {k: float(np.median([m[k] for m in ms])) for k in ("rel_f", "rel_f_offtraj")}
        how = "median " if len(ms) > 1 else ""
        out += [f"**Warning**: {w}.\n" for w in worse_than_zero(_label(law), rel, how)]
    return out


def _flag_lines(sc, runs: dict[str, list[dict[str, Any]]]) -> list[str]:
    """Saturation, tracking failure and the integration rule, one line each."""
    every = [m for ms in runs.values() for m in ms]
    sat = ", ".join(
        f"{law} {sum(m['saturated_steps'] for m in ms)} of {sum(m['steps'] for m in ms)} steps"
        for law, ms in runs.items()
    )
    failed = ", ".join(f"{law} {_count(ms, 'tracking_failed')}" for law, ms in runs.items())
    tol = sc.metrics.integration_tolerance
    gaps = [m for m in every if m.get("integration_valid") is False]
    worst = max((m.get("integration_gap_rel_max") or 0.0) for m in every)
    rule = (
        f"held in every run (worst {number(worst, '.3g')})"
        if not gaps
        else f"BROKEN in {len(gaps)} of {len(every)} runs (worst {number(worst, '.3g')}): "
        f"{gaps[0]['integration_cause']}"
    )
    return [
        f"Saturated control steps (the motors' limits): {sat}. Tracking failed (RMS ‖e‖ above "
        f"half the reference's RMS size): {failed}.",
        "",
        f"Integration rule (|Δq̇/dt − q̈_MuJoCo| per physics step ≤ {tol:g} · max(1, |q̈|): the "
        f"step advances the plant the truth describes): {rule}.",
        "",
    ]


def _count(ms: list[dict[str, Any]], key: str) -> str:
    return f"{sum(bool(m[key]) for m in ms)}/{len(ms)}"


def _fe_line(sc, runs: dict[str, list[dict[str, Any]]]) -> str:
    """How many runs reached the FE condition and a full-rank stack (identify/fe.py)."""
    rho = next(m["rho"] for ms in runs.values() for m in ms)
    cells = []
    for law in [law for law in runs if get_law(law).has_stack]:
        fe = [m["fe_time"] for m in runs[law] if m["fe_time"] is not None]
        full = sum(m["full_rank_time"] is not None for m in runs[law])
        when = f", first at median t = {np.median(fe):.3g} s" if fe else ""
        n = len(runs[law])
        cells.append(f"{law}: FE in {count(len(fe), n)}{when}; rank ρ in {count(full, n)}")
    return (
        f"Finite excitation (λmin(Σ Φ′ᵢᵀΦ′ᵢ) ≥ λ_e = {sc.metrics.lambda_e:g}, ρ = {rho}): "
        + "; ".join(cells)
        + "."
    )


def _aggregate(runs: dict[str, list[dict[str, Any]]], metric: str) -> dict[str, Any]:
    return {
        law: {"value": o.to_dict(), "improvement": None if i is None else i.to_dict()}
        for law, (o, i) in law_stats(runs, metric).items()
    }


def _oracle_lines(sc, runs, orc: dict[str, Any]) -> list[str]:
    o, first = sc.oracle, next(iter(orc["per_law"].values()))
    gaps = []
    for law in runs:
        on = np.median([m["rms_f"] for m in runs[law]]) - orc["per_law"][law]["oracle_rms_f"]
        off = np.median([m["rms_f_offtraj"] for m in runs[law]]) - first["oracle_rms_f_offtraj"]
        gaps.append(f"{law} {number(on, '.3g')} / {number(off, '.3g')}")
    dist = _distances(orc["per_law"])
    return [
        f"Oracle θ* (the same network fitted offline to L(θ), σ = {o.sigma:g}, on "
        f"{o.omega_points} points of Ω and {o.trajectory_points} of the reference; "
        f"{o.restarts} random starts and the laws' θ̂(T); training RMS {orc['rms_train']:.3g}): "
        f"floor on the trajectory {first['oracle_rms_f']:.4g}, off the trajectory "
        f"{first['oracle_rms_f_offtraj']:.4g} rad/s². Gap to the floor (median − floor, on / "
        f"off): " + "; ".join(gaps) + ". Identification in function space, mean over Ω of "
        f"‖Φ(·, θ̂(T)) − Φ(·, θ*)‖ (first seed): {dist} rad/s² (weight distances, blind to "
        "the network's symmetries, are in results.json only, raw and aligned).",
        "",
        _trajectory_line(orc["trajectory"]),
        *_rls_lines(orc),
    ]


def _distances(per_law: dict[str, dict[str, Any]]) -> str:
    """ "alg1 0.12, alg2 0.31, …": each law's mean ‖Φ(·, θ̂(T)) − Φ(·, θ*)‖ over Ω."""
    return ", ".join(
        f"{law} {number(v['function_distance_omega'], '.3g')}" for law, v in per_law.items()
    )


def _fair_lines(cmp: Comparison) -> list[str]:
    """The headline beside the variants that judge it: dither off, and every law tuned; and
    how much of the baseline's weight change is the dither's."""
    runs, fair = cmp.runs, cmp.fair
    if "alg1" not in runs:
        return []
    rows = [(f"as run (γ3 = {cmp.scenario.gains.gamma3:g})", runs["alg1"], runs[BASELINE])]
    off = fair.get(DITHER_OFF, {})
    if "alg1" in off and BASELINE in off:
        rows.append((DITHER_OFF, off["alg1"], off[BASELINE]))
    if cmp.tuned:
        rows.append((TUNED, cmp.tuned["alg1"], cmp.tuned[BASELINE]))
    out = [
        "## Fair comparisons",
        "",
        "Algorithm 1 against the baseline as run, "
        + ("with the dither off for both, " if off else "")
        + "and with each law at its own tuned Γ(0) scale (the section above). "
        "RMS ‖f − f̂‖ on / off the trajectory "
        "[rad/s²] (median over seeds); improvement: paired by seed, median and bootstrap 95 % "
        "interval.",
        "",
        "| variant | Algorithm 1 on / off | baseline on / off | improvement on | improvement off |",
        "|---|---|---|---|---|",
    ]
    for label, alg1, base in rows:
        cells = [label]
        for ms in (alg1, base):
            pair = (number(median([m[k] for m in ms]), ".3g") for k in ("rms_f", "rms_f_offtraj"))
            cells.append(" / ".join(pair))
        cells += [_gain(alg1, base, key, "–") for key in ("rms_f", "rms_f_offtraj")]
        out.append("| " + " | ".join(cells) + " |")
    comparators = [law for law in runs if not get_law(law).paper]
    if comparators and not any(law in off for law in comparators):
        out += [
            "",
            "The comparators with the dither off (whether the paper's dither helps a linear "
            "model): `--dither-off`; the excitation study has RBF-CL's at 20 seeds.",
        ]
    for law in [law for law in off if not get_law(law).paper and law in runs]:
        on_, off_ = runs[law], off[law]
        words = [
            f"{w} {number(median([m[k] for m in on_]), '.3g')} → "
            f"{number(median([m[k] for m in off_]), '.3g')}"
            for k, w in (("f_band0", "near the data"), ("f_band_omega", "over Ω"))
        ]
        out += [
            "",
            f"{_label(law)} with the dither (γ3 = {cmp.scenario.gains.gamma3:g}) → without: "
            + ", ".join(words)
            + " rad/s² (f̂(T), median over seeds): the dither belongs to the paper's DNN law; "
            "whether it helps another model is this row's result.",
        ]
    align = median(cmp.dither_alignment)
    if align > ALIGNED:
        verdict = (
            "most of it may be a drift along the dither's direction, which Algorithm 1's "
            "shrinking Γ does not follow: read the improvement with the dither-off row beside it"
        )
    else:
        verdict = (
            f"the dither is not what moves it (at most {percent(ALIGNED, 0)}, so the pair is "
            "not rerun with the dither off)"
        )
    sentence = (
        f"The baseline's weight change θ̂(T) − θ̂(0) is {percent(align, 0)} aligned with the "
        f"dither's direction 1_ρ (|cos|, median over seeds): {verdict}."
    )
    return [*out, "", sentence, ""]


TUNED_ROWS = (  # (metric, words): what the tuned section compares
    ("f_band0", "near the data (band ≤ 0.1) at T"),
    ("f_band_omega", "over Ω at T"),
    ("rms_f", "RMS ‖f − f̂‖ along the run"),
)


def _tuned_table(cmp: Comparison) -> list[str]:
    """Per law: its tuned Γ(0) scale and its errors of :data:`TUNED_ROWS`, published → tuned
    (median over seeds), as a markdown table."""
    tu, runs, tuned = cmp.tuning, cmp.runs, cmp.tuned
    out = [
        "| law | tuned c | " + " | ".join(w for _, w in TUNED_ROWS) + " |",
        "|---|---|" + "---|" * len(TUNED_ROWS),
    ]
    for law in runs:
        c = tu["scale"][law]
        edge = " (grid edge)" if c in (min(tu["grid"]), max(tu["grid"])) else ""
        cells = [
            ("—" if law in cmp.tuned_only else number(median([m[k] for m in runs[law]]), ".3g"))
            + f" → {number(median([m[k] for m in tuned[law]]), '.3g')}"
            for k, _ in TUNED_ROWS
        ]
        out.append(f"| {_label(law)} | {c:g}{edge} | " + " | ".join(cells) + " |")
    return out


def headline(cmp: Comparison) -> str:
    """One line (``compare -q``): each law's end-of-run error of f̂ near the data (median over
    seeds; tuned where the comparison tuned), beside f̂ ≡ 0's."""
    runs = cmp.tuned if cmp.tuned else cmp.runs
    zero = median([m["f_band0_zero"] for ms in cmp.runs.values() for m in ms])
    cells = ", ".join(
        f"{_label(law)} {number(median([m['f_band0'] for m in ms]), '.3g')}"
        for law, ms in runs.items()
        if ms
    )
    which = "tuned" if cmp.tuned else "as published"
    return (
        f"{cmp.scenario.name}: error of f̂ near the data at T [rad/s²], {which}, median over "
        f"{len(cmp.seeds)} seed{'s' * (len(cmp.seeds) > 1)}: {cells}; f̂ ≡ 0 {number(zero, '.3g')}"
    )


def summary(cmp: Comparison, out: str | Path) -> str:
    """What the console shows of a comparison (≤ 20 lines): what ran, each law's errors of f̂
    published → tuned, what f̂ ≡ 0 would score, the verdicts that void a number, and where
    the full report is."""
    sc, k = cmp.scenario, len(cmp.seeds)
    zero = median([m["f_band0_zero"] for ms in cmp.runs.values() for m in ms])
    lines = [
        f"{sc.name}: {len(cmp.laws)} laws × {k} seed{'s' * (k > 1)}, {sc.sim.duration:g} s "
        f"each{_both_ways(cmp)} (medians over seeds; errors of f̂ [rad/s²], published → tuned):",
    ]
    if cmp.tuned and cmp.tuning is not None:
        lines += _tuned_table(cmp)
    else:
        lines += [
            f"| {_label(law)} | near the data {number(median([m['f_band0'] for m in ms]), '.3g')}"
            f" | over Ω {number(median([m['f_band_omega'] for m in ms]), '.3g')} |"
            for law, ms in cmp.runs.items()
        ]
    unlearned = _not_learned(cmp, zero)
    verdict = (
        f"; not learned there (within {100 * (1 - NOT_LEARNED):.0f} % of it, medians): "
        + ", ".join(unlearned)
        if unlearned
        else ""
    )
    lines.append(f"f̂ ≡ 0 would score {number(zero, '.3g')} near the data{verdict}.")
    rec = _recorded(cmp)
    if rec is not None:
        keys = TUNED_ROWS[:2]
        tuned = {law: v["tuned"] for law, v in rec["laws"].items() if law in cmp.runs}
        lines += [
            f"One seed moves these numbers; the scenario's record over {len(rec['seeds'])} "
            f"seeds (`{cmp.record['path']}`), each law tuned, improvement over the tuned "
            "baseline, median (95 % interval):",
            *_improvements(tuned, keys),
        ]
        if cmp.record.get("note"):
            lines.append(f"(record {cmp.record['note']})")
    elif k == 1:
        lines.append(
            "One seed: θ̂(0) moves these numbers; `--seeds 10` gives medians and intervals."
        )
    warned = [w.strip() for w in _warnings(cmp.runs)]
    lines += warned[:2] + ([f"… and {len(warned) - 2} more in the report."] * (len(warned) > 2))
    lines.append(f"The full report: {Path(out) / 'report.md'} (figures, results, recording).")
    return "\n".join(lines)


def _not_learned(cmp: Comparison, zero: float) -> list[str]:
    """The laws (as published, and tuned) whose median end-of-run error near the data is
    within 10 % of f̂ ≡ 0's: a verdict, not a score."""
    if not zero or zero != zero:
        return []
    out = []
    groups = [("as published", cmp.runs), ("tuned", cmp.tuned or {})]
    for words, runs in groups:
        for law, ms in runs.items():
            if words == "as published" and law in cmp.tuned_only:
                continue  # its one run is its tuned one
            near = median([m["f_band0"] for m in ms]) if ms else float("nan")
            if near == near and near >= NOT_LEARNED * zero:
                out.append(f"{_label(law)} {words}")
    return out


def _both_ways(cmp: Comparison) -> str:
    """How the summary's laws ran: as published and tuned, a comparator tuned only."""
    if not cmp.tuned:
        return ""
    if not cmp.tuned_only:
        return ", each as published and tuned"
    return ", as published and tuned (—: a comparator, tuned only)"


CAPTIONS = {  # what to look at in each of the comparison's figures (report.md, report.html)
    "tracking_error": "Tracking error per joint. The first second is the start's transient "
    "from x(0) off the reference; what tells the laws apart is the level after it (the table's "
    "rows after 5 s and over the second half).",
    "input": "The control u and the motor torque τ: the baseline's per joint, and each law's "
    "distance from it, ‖u − u_baseline‖ — how differently the laws drive the same arm.",
    "f_vs_fhat": "The true f (Pinocchio) against each law's f̂ along the run, per joint: f̂ "
    "should follow f once the stack fills (t ≥ t_Δ).",
    "function_error": "‖f − f̂‖ along the trajectory (top) and e_OT(t), the mean error at the "
    "fixed test points of Ω (bottom), with f̂ ≡ 0's level: a law below it has learned "
    "something there.",
    "theta_norm": "‖θ̂‖ per layer: the projection keeps it within θ̄; a steady drift is the "
    "dither or the leakage, not learning.",
    "excitation": "λmin of the stack's ΣΦ′ᵀΦ′ against λ_e (the FE condition) and Γ's "
    "eigenvalue range within its bounds: whether the data excite every weight.",
    "where_data": "Where the data are: the visited states (black) inside Ω (dashed) on pairs "
    "of state coordinates, and the test points coloured by the lead law's error at the end — "
    "low along the line, rising away from it. A 2-D shadow of the 2n-D state: a point that "
    "looks near the line may be far from it in the other coordinates.",
    "band_errors": "The end-of-run error of f̂ by distance from the visited states: near the "
    "data (left) is where a law can have learned f; far from it every law tends to f̂ ≡ 0's "
    "level. θ* and θ*_traj are the best fits of the network on Ω and on the curve.",
}


def _drift_lines(runs: dict[str, list[dict[str, Any]]]) -> list[str]:
    """The laws whose off-trajectory error e_OT(t) ends more than 5 % above its best, said
    (the table's min and final rows, first seed)."""
    out = []
    for law, ms in runs.items():
        m = ms[0]
        best, last, when = (
            m.get("f_offtraj_min"),
            m.get("f_offtraj_final"),
            m.get("f_offtraj_min_t"),
        )
        if best and last and when is not None and last > DRIFT * best:
            out.append(
                f"{_label(law)} {number(best, '.3g')} at {when:.1f} s → {number(last, '.3g')} at T"
            )
    if not out:
        return []
    return [
        "Off the trajectory the error drifts up after its best (e_OT(t), first seed): "
        + "; ".join(out)
        + " — what the law learned early is partly unlearned by the end.",
        "",
    ]


DRIFT = 1.05  # e_OT(T) / min e_OT above which the report says the error drifted up


def _summary_lines(cmp: Comparison) -> list[str]:
    """The report's opening: what ran, the answer in three sentences (near the data, over Ω,
    and how far one seed can be trusted — the scenario's record, or this comparison's own
    seeds) and the verdicts that void a number. The laws as the headline reads them: tuned
    where the comparison tuned."""
    runs, k = (cmp.tuned or cmp.runs), len(cmp.seeds)
    which = "tuned" if cmp.tuned else "as published"

    def med(law: str, key: str) -> float:
        return median([m[key] for m in runs[law]])

    def lowest(key: str) -> str:
        return min(runs, key=lambda law: med(law, key))

    zero = median([m["f_band0_zero"] for ms in cmp.runs.values() for m in ms])
    near, wide = lowest("f_band0"), lowest("f_band_omega")

    def others(key: str, best: str) -> str:
        shown = [law for law in ("alg1", BASELINE) if law in runs and law != best]
        return "; ".join(f"{_label(law)} {number(med(law, key), '.3g')}" for law in shown)

    seeds = f"{k} seed{'s' * (k > 1)}"
    lines = [
        "## Summary",
        "",
        f"{len(cmp.laws)} laws × {seeds}, {cmp.scenario.sim.duration:g} s each; errors of f̂ "
        f"[rad/s²] at the end of the run, {which}, median over seeds"
        + (" (a comparator: tuned only)" if cmp.tuned_only else "")
        + ".",
        "",
        f"- **Near the data** (within 0.1 half-widths of the visited states): "
        f"{_label(near)} ends lowest, {number(med(near, 'f_band0'), '.3g')}"
        + (f"; {others('f_band0', near)}" if others("f_band0", near) else "")
        + f"; f̂ ≡ 0 would score {number(zero, '.3g')}.",
        f"- **Over Ω**: {_label(wide)} ends lowest, {number(med(wide, 'f_band_omega'), '.3g')}"
        + (f"; {others('f_band_omega', wide)}" if others("f_band_omega", wide) else "")
        + ".",
        "- **{}**{}".format(*_trust_sentence(cmp)),
        "",
        f"Verdicts: {_verdicts(cmp, zero)}.",
        "",
    ]
    return lines


def _trust_sentence(cmp: Comparison) -> tuple[str, str]:
    """How far the seeds carry Algorithm 1's lead over the tuned baseline — the record's
    interval, this comparison's own (several seeds), or the one-seed caveat — as (its lead
    words, the rest)."""
    rec = _recorded(cmp)
    if rec is not None:
        tuned, k = {law: v["tuned"] for law, v in rec["laws"].items()}, len(rec["seeds"])
        where = f"the scenario's record, {k} seeds"
    elif len(cmp.seeds) > 1 and cmp.tuned:
        tuned, k, where = cmp.tuned, len(cmp.seeds), f"these {len(cmp.seeds)} seeds"
    else:
        return "One seed", ": θ̂(0) moves these numbers; `--seeds 10` gives intervals."
    if "alg1" not in tuned or BASELINE not in tuned:
        return f"Over {where}", ": no Algorithm 1 or baseline to compare."
    parts = [
        f"{_gain(tuned['alg1'], tuned[BASELINE], key)} {words}"
        for key, words in (("f_band0", "near the data"), ("f_band_omega", "over Ω"))
    ]
    return (
        f"Over {where}",
        f", Algorithm 1 tuned is better than the tuned baseline by {' and '.join(parts)} "
        "(median and bootstrap 95 % interval, paired by seed).",
    )


def _verdicts(cmp: Comparison, zero: float) -> str:
    """The verdicts in one sentence: laws that learned nothing near the data, failed tracking,
    divergence, the integration rule."""
    unlearned = _not_learned(cmp, zero)
    every = {law: [*cmp.runs[law], *(cmp.tuned or {}).get(law, [])] for law in cmp.runs}
    failed = [law for law, ms in every.items() if any(m.get("tracking_failed") for m in ms)]
    diverged = [law for law, ms in every.items() if any(m.get("diverged") for m in ms)]
    broken = [
        law for law, ms in every.items() if any(m.get("integration_valid") is False for m in ms)
    ]
    return "; ".join(
        [
            "not learned near the data (within 10 % of f̂ ≡ 0): "
            + (", ".join(unlearned) if unlearned else "none"),
            "tracking failed: " + (", ".join(map(_label, failed)) if failed else "none"),
            "diverged: " + (", ".join(map(_label, diverged)) if diverged else "none"),
            "the integration rule "
            + (f"BROKEN in {', '.join(map(_label, broken))}" if broken else "held"),
        ]
    )


def _tuned_only_lines(cmp: Comparison) -> list[str]:
    """The sentence saying which comparators run at their tuned gains throughout."""
    if not cmp.tuned_only or cmp.tuning is None:
        return []
    which = ", ".join(f"{_label(law)} (c = {cmp.tuning['scale'][law]:g})" for law in cmp.tuned_only)
    return [
        "",
        f"{which} run at their tuned Γ(0) = c·Gamma0 everywhere in this report, figures and "
        "recording included: the paper chose its gains for the DNN, so a comparator has no "
        "published ones (the tuning protocol: the section on each law tuned).",
        "",
    ]


def _tuned_lines(cmp: Comparison) -> list[str]:
    """Each law as published and tuned (studies/tune.py): its chosen Γ(0) scale, its errors
    both ways, and every law's improvement over the baseline when both are tuned."""
    if not cmp.tuned or cmp.tuning is None:
        return []
    tu, tuned = cmp.tuning, cmp.tuned
    where = {
        "scenario": "the scenario file's [tuned] section",
        "cache": "the tuning cache",
        "scan": "a scan run now (cached)",
    }[tu["source"]]
    out = [
        "## Each law as published and tuned",
        "",
        f"Every law's Γ(0) = c·Gamma0 chosen by the same protocol (studies/tune.py, protocol "
        f"{tu['protocol']}: c on {number(min(tu['grid']), '.3g')} … "
        f"{number(max(tu['grid']), '.3g')} in half-decade steps, tuning seeds "
        f"{', '.join(map(str, tu['seeds']))}, criterion {tu['criterion']}); from {where}. The "
        "feedback gains stay the scenario's. Errors of f̂ [rad/s²], published → tuned, median "
        "over seeds"
        + (
            "; — where a comparator has no published gains (it runs tuned only)."
            if cmp.tuned_only
            else "."
        ),
        "",
        *_tuned_table(cmp),
    ]
    out += [
        "",
        "Improvement over the tuned baseline, both tuned (paired by seed, median and bootstrap "
        "95 % interval):",
        "",
        *_improvements(tuned),
    ]
    return [*out, *_record_lines(cmp), ""]


def _improvements(tuned: dict[str, list[dict[str, Any]]], keys=TUNED_ROWS) -> list[str]:
    """Per law, its paired improvement over the baseline in each of ``keys`` (median and
    bootstrap 95 % interval over seeds), as a markdown table."""
    out = [
        "| law | " + " | ".join(w for _, w in keys) + " |",
        "|---|" + "---|" * len(keys),
    ]
    for law in [law for law in tuned if law != BASELINE]:
        cells = [_gain(tuned[law], tuned[BASELINE], key) for key, _ in keys]
        out.append(f"| {_label(law)} | " + " | ".join(cells) + " |")
    return out


def _gain(mine: list[dict], base: list[dict], key: str, to: str = " to ") -> str:
    """The paired improvement of ``mine`` over ``base`` on ``key``, median and bootstrap 95 %
    interval over seeds (a fixed generator), as a cell: "68.8 % (61 % to 72 %)"."""
    g = paired_improvement([m[key] for m in mine], [m[key] for m in base], np.random.default_rng(0))
    ci = f" ({percent(g['lo'], 0)}{to}{percent(g['hi'], 0)})" if g["n"] > 1 else ""
    return percent(g["median"]) + ci


def _recorded(cmp: Comparison) -> dict[str, Any] | None:
    """The scenario's multi-seed record (studies/record.py) when this comparison has fewer
    seeds than a record; else None."""
    rec = (cmp.record or {}).get("record")
    return rec if rec is not None and len(cmp.seeds) < MIN_SEEDS else None


def _record_lines(cmp: Comparison) -> list[str]:
    """The record's improvements with their intervals, or why it is not shown."""
    rec, info = _recorded(cmp), cmp.record or {}
    if rec is None:
        return ["", f"Record: {info['note']}."] if info.get("note") else []
    tuned = {law: v["tuned"] for law, v in rec["laws"].items() if law in cmp.runs}
    k = len(rec["seeds"])
    note = f" ({info['note']})" if info.get("note") else ""
    return [
        "",
        f"The scenario's record, {k} seeds ({_seed_words(rec['seeds'])}; `{info['path']}`)"
        f"{note} — the same improvements with the intervals one seed cannot give:",
        "",
        *_improvements(tuned),
    ]


def _seed_words(seeds: list[int]) -> str:
    run = seeds == list(range(seeds[0], seeds[0] + len(seeds)))
    return f"seeds {seeds[0]}–{seeds[-1]}" if run else "seeds " + ", ".join(map(str, seeds))


def _band_lines(cmp: Comparison) -> list[str]:
    """Errors by distance from the data (identify/bands.py): per band the laws' medians over
    seeds, f̂ ≡ 0, θ* and the best fit to the visited data; and the function distance to θ*."""
    runs, orc = cmp.runs, cmp.oracle
    first = next(iter(orc["per_law"].values()))
    edges = first["band_edges"]
    names = band_labels(tuple(edges))
    lead = next(iter(runs.values()))[0]
    laws = list(runs)
    head = [
        "band (distance to the data)",
        "points",
        *(_label(law) for law in laws),
        "f̂ ≡ 0",
        "θ*",
        "best fit to the curve θ*_traj",
    ]
    out = [
        "## Where f is learned: errors by distance from the data",
        "",
        "Each test point (uniform in Ω, and near the visited states) is binned by its distance "
        "to the states the run visited, in half-widths of Ω. Cells: mean ‖f − f̂‖ over the band "
        "at the end of the run [rad/s²] (median over seeds); f̂ ≡ 0 and the oracles on the "
        "first seed's test set; points: the first law's first seed. θ*_traj is the best fit "
        "to the data along the curve — what the curve determines near it, not a floor off it.",
        "",
        "| " + " | ".join(head) + " |",
        "|---" * len(head) + "|",
    ]
    traj = orc["trajectory"]["per_law"][laws[0]]
    for i, name in enumerate(names):
        cells = [name, str(lead[f"f_band{i}_count"])]
        cells += [number(median([m[f"f_band{i}"] for m in runs[law]]), ".3g") for law in laws]
        cells += [
            number(lead[f"f_band{i}_zero"], ".3g"),
            number(first[f"oracle_band{i}"], ".3g"),
            number(traj[f"oracle_band{i}"], ".3g"),
        ]
        out.append("| " + " | ".join(cells) + " |")
    out += [
        "",
        "Identification in function space, mean ‖Φ(·, θ̂(T)) − Φ(·, θ*)‖ per band [rad/s²], "
        "first seed:",
        "",
        "| band | " + " | ".join(_label(law) for law in laws) + " |",
        "|---" * (len(laws) + 1) + "|",
    ]
    per = orc["per_law"]
    for i, name in enumerate([*names, "Ω (uniform points)"]):
        key = (
            (lambda v, i=i: v["function_distance"][i])
            if i < len(names)
            else (lambda v: v["function_distance_omega"])
        )
        out.append(f"| {name} | " + " | ".join(number(key(per[law]), ".3g") for law in laws) + " |")
    return [*out, "", _nothing_line(runs, cmp.tuned), ""]


def _nothing_line(runs, tuned) -> str:
    """Per law, the seeds that learned nothing near the data (studies/stats.learned_nothing):
    what a median over a bimodal outcome hides."""

    def cells(group) -> str:
        return ", ".join(
            f"{_label(law)} {count(*nothing_learned(ms), short=True)}" for law, ms in group.items()
        )

    text = (
        f"Seeds that learned nothing near the data (f̂(T) within the first band at "
        f"≥ {NOTHING_LEARNED:g} × f̂ ≡ 0's error): {cells(runs)}"
    )
    return text + (f"; tuned: {cells(tuned)}." if tuned else ".")


def _trajectory_line(traj: dict[str, Any]) -> str:
    """θ*_traj: the best fit to the data along the curve."""
    first = next(iter(traj["per_law"].values()))
    dist = _distances(traj["per_law"])
    return (
        f"θ*_traj, the best fit to the data along the curve (the reference's states alone; "
        f"training RMS {traj['rms_train']:.3g}): on the trajectory {first['oracle_rms_f']:.4g}, "
        f"off it {first['oracle_rms_f_offtraj']:.4g} rad/s² — off the curve the data do not "
        f"determine it, so this is no floor there; mean over Ω of ‖Φ(·, θ̂(T)) − "
        f"Φ(·, θ*_traj)‖ (first seed): {dist}."
    )


def _pair(m: dict[str, float], suffix: str = "") -> str:
    return f"{number(m['rms_f' + suffix])} / {number(m['rms_f_offtraj' + suffix])}"


def _rls_lines(orc: dict[str, Any]) -> list[str]:
    rls = orc["rls"]
    if rls is None:
        return []
    return [
        "",
        "Rigid-body comparator (identify/rls.py: RLS on Pinocchio's joint-torque regressor plus "
        "armature, viscous and Coulomb columns, fed Algorithm 1's measured q, q̇, τ and the "
        "observer's q̈ estimate from t_Δ on, first seed): RMS ‖f − f̂‖ on / off the trajectory "
        f"{_pair(rls['observer'])} over the run, {_pair(rls['observer'], '_late')} over its "
        f"second half (rad/s²). The same with the exact q̈ = f + u instead of the observer's: "
        f"{_pair(rls['exact'])}, second half {_pair(rls['exact'], '_late')} — the regressor "
        "multiplies q̈ by the inertial parameters, so the observer's error biases RLS, and the "
        "first estimates after t_Δ (few samples, M̂ barely positive definite) can be far off. "
        f"Forgetting factor {rls['observer'].get('forget', 1.0):g} per sample.",
        *[
            f"\n**The comparator DIVERGED** ({kind} q̈): {comparator_divergence(rls[kind])} — "
            "its numbers are not a fit."
            for kind in ("observer", "exact")
            if rls[kind].get("diverged")
        ],
    ]


def _model_words(title: str, cfg, default: str, parts: list[str], tail: str) -> str:
    """ "Title: default." for a section left at its defaults, else "Title: the options that are
    on; … (tail)." — the one sentence a report gives a measurement or drive model."""
    if cfg == type(cfg)():
        return f"{title}: {default}."
    return f"{title}: " + "; ".join(p for p in parts if p) + f" ({tail})."


def _delay(steps: int) -> str:
    return f"a delay of {steps} control step{'s' * (steps > 1)}" if steps else ""


def sensing_words(sc) -> str:
    """The measurement model of ``sc`` in one sentence (sim/measure.py)."""
    c = sc.sensing
    if c.velocity == "difference":
        velocity = "the velocity by backward differences of the measured position"
    else:
        velocity = f"velocity noise σ = {c.velocity_noise:g} rad/s" if c.velocity_noise else ""
    parts = [
        f"position noise σ = {c.position_noise:g} rad (or m) per joint" if c.position_noise else "",
        f"an encoder of {c.counts} counts per revolution (or metre)" if c.counts else "",
        velocity,
        f"a low-pass of order {c.filter_order} at {c.cutoff_hz:g} Hz on the velocity"
        if c.filter_order
        else "",
        _delay(c.delay),
    ]
    exact = "exact — the controller reads MuJoCo's q and q̇ at the control instant (no noise, "
    tail = "the noise from the run's seed, its own stream; every score uses the true state"
    return _model_words("Sensing", c, exact + "no quantization, no delay)", parts, tail)


def actuation_words(sc) -> str:
    """The drive model of ``sc`` in one sentence (sim/actuate.py)."""
    c = sc.actuation
    noise = f"torque noise σ = {100 * c.torque_noise:g} % of the command" if c.torque_noise else ""
    ripple = (
        f"a torque ripple of ±{100 * c.ripple:g} %, {c.ripple_periods:g} periods per "
        "revolution (or metre)"
        if c.ripple
        else ""
    )
    ideal = "ideal — the motors apply the commanded torque at once"
    tail = "the controller knows only the command; the truth check uses what was applied"
    return _model_words("Actuation", c, ideal, [noise, _delay(c.delay), ripple], tail)


def events_words(sc) -> str:
    """The run's events in one sentence (sim/events.py)."""
    c = sc.events
    payload = (
        f"a payload of {c.payload_mass:g} kg on body '{c.payload_body}' at "
        f"{[round(p, 4) for p in c.payload_pos or []]} m from t = {c.payload_time:g} s (the "
        "truth follows the loaded arm from then on)"
        if c.payload_mass
        else ""
    )
    disturbance = ""
    if c.disturbance != "none":
        until = "the end" if c.disturbance_stop is None else f"{c.disturbance_stop:g} s"
        shape = "a step" if c.disturbance == "step" else f"a sine of {c.disturbance_hz:g} Hz"
        disturbance = (
            f"an external disturbance torque, {shape} of {c.disturbance_torque} N m, from "
            f"{c.disturbance_start:g} s to {until} (f̂ can only absorb it as if it were part "
            "of f: ‖f − f̂‖ measures against f alone)"
        )
    tail = "the controller is told nothing"
    return _model_words("Events", c, "none", [payload, disturbance], tail)


EVENT_ROWS = (
    ("event_f_before", "RMS ‖f − f̂‖, the 5 s before the event [rad/s²]"),
    ("event_f_peak", "peak of its 1-s trailing RMS after the event [rad/s²]"),
    ("event_f_after", "RMS ‖f − f̂‖, the run's last 5 s [rad/s²]"),
    ("event_e_before", "RMS ‖e‖, the 5 s before the event [rad]"),
    ("event_e_after", "RMS ‖e‖, the run's last 5 s [rad]"),
)


def _event_lines(sc, runs: dict[str, list[dict[str, Any]]]) -> list[str]:
    """Before and after the run's event, and the time to recover (metrics.recovery_metrics)."""
    first = next(iter(runs.values()))[0]
    if "event_t" not in first:
        return []
    laws = list(runs)
    out = [
        f"## After the event at t = {first['event_t']:g} s",
        "",
        "Settled: the 1-s trailing RMS of ‖f − f̂‖ (f of the moment) back within 20 % of "
        "its level in the 5 s before the event and staying there to the end of the run; first "
        "dip: the first time it is back within 20 %, which may not last. Times from the event "
        "(1 s is the shortest the window can report); a law whose error before the event was "
        "within 10 % of f̂ ≡ 0's had learned nothing to recover.",
        "",
        "| | " + " | ".join(_label(law) for law in laws) + " |",
        "|---" * (len(laws) + 1) + "|",
    ]
    for key, label in EVENT_ROWS:
        cells = [_fmt(Stat.of([m[key] for m in runs[law]])) for law in laws]
        out.append(f"| {label} | " + " | ".join(cells) + " |")
    for key, label, word in (
        ("event_settled_s", "settled (within 20 % to the end)", "settled"),
        ("event_first_dip_s", "first dip within 20 %", "back"),
    ):
        cells = [
            recovered(
                [m.get(key) for m in runs[law]],
                word=word,
                nothing=[m.get("event_nothing_to_recover", False) for m in runs[law]],
            )
            for law in laws
        ]
        out.append(f"| {label} | " + " | ".join(cells) + " |")
    return [*out, ""]


def parameters(sc, rho: int) -> list[str]:
    """The scenario's parameters a reader needs beside the table (gains, network, t_Δ, stack,
    dither, X_OT), as a short table."""
    g, st, m, net = sc.gains, sc.stack, sc.metrics, sc.network
    omega = f"[{m.offtraj_low}, {m.offtraj_high}] per coordinate of X = [q; q̇]"
    rows = [
        (
            "control, observer gains",
            f"α1 = {g.alpha1:g}, α2 = {g.alpha2:g}, k1 = {g.k1:g}, k_Δ = {g.k_delta:g} [1/s]",
        ),
        (
            "update-law gains",
            f"β = {g.beta:g}, γ1 = {g.gamma1:g}, γ2 = {g.gamma2:g}, "
            f"γ3 = {g.gamma3:g} (the baseline sets γ1 = γ2 = 0)",
        ),
        (
            "LS gain Γ",
            f"Γ(0) = {g.Gamma0:g}·I, λ_Γ ∈ [{g.Gamma_lambda_min:g}, {g.Gamma_lambda_max:g}]",
        ),
        (
            "network",
            f"widths {net.widths}, {net.activation}, ρ = {rho} weights; input "
            f"scaling {net.input_scaling}, output scaling {net.output_scaling}",
        ),
        (
            "history stack",
            f"{st.policy}, {st.window} samples, refreshed every {st.refresh}, "
            f"from t_Δ = {st.t_delta:g} s; re-evaluated at θ̂: {st.reevaluate}",
        ),
        ("dither", f"placement {sc.dither.placement}, shape {sc.dither.shape}"),
        (
            "X_OT (e_OT's test points)",
            f"{m.offtraj_points} points uniform in Ω = {omega}, "
            f"seed {m.offtraj_seed} (the same for every law and run)",
        ),
        (
            "timing",
            f"control at {1 / sc.sim.control_dt:g} Hz, physics "
            f"{sc.sim.integrator} at {1e3 * sc.sim.physics_dt:g} ms, T = {sc.sim.duration:g} s",
        ),
    ]
    return ["| parameter | value |", "|---|---|", *[f"| {a} | {b} |" for a, b in rows], ""]


def _one_seed(sc, seeds: list[int]) -> list[str]:
    """With one seed: say that one seed is noisy, and how to get medians over ten."""
    if len(seeds) > 1:
        return []
    return [
        f"One seed is noisy: θ̂(0) is random, and the laws' errors and improvements vary "
        "from seed to seed by more than the differences a single run shows. For medians "
        f"and interquartile ranges over ten seeds: `lbcl-mj compare {sc.source} --seeds "
        "10`.",
        "",
    ]


def report_text(cmp: Comparison, figures: list[Path] = (), record: bool = False) -> str:
    """The comparison's ``report.md`` (the figures and the recording listed if written)."""
    return _report(cmp, list(figures), record)


def _report(cmp: Comparison, figures: list[Path], record: bool) -> str:
    sc, seeds, runs, orc = cmp.scenario, cmp.seeds, cmp.runs, cmp.oracle
    residual = cmp.truth_residual_max
    labels = [_label(law) for law in runs]
    names = ", ".join(labels[:-1]) + " and " + labels[-1] if len(labels) > 1 else labels[0]
    which = f"seed {seeds[0]}" if len(seeds) == 1 else f"seeds {seeds[0]}–{seeds[-1]}, median [IQR]"
    tol = sc.metrics.truth_tolerance
    held = all(m.get("truth_valid", True) for ms in runs.values() for m in ms)
    verdict = "within" if held else "ABOVE (the f-errors are not a valid score)"
    lines = [
        f"# {sc.name}: {names}",
        "",
        f"{sc.description} — scenario `{sc.source}`, {sc.sim.duration:g} s, {which}; the "
        f"{WORDS.get(len(runs), len(runs))} laws start from the same θ̂(0) in each seed. e_OT(t) "
        "is the off-trajectory error at time t, the mean over the fixed test points X_OT of "
        "‖f − f̂‖ (the figures' lower panel); n/a: the law does not have the quantity (the baseline "
        'has no stack). "f̂ ≡ 0 would score" is RMS ‖f‖ along each law\'s own trajectory, so '
        "it differs a little between laws whose runs differ; off the trajectory it is the mean "
        "‖f‖ over X_OT, the same for every law (after a payload: the loaded arm's f).",
        "",
        *_summary_lines(cmp),
        "## The runs",
        "",
        *parameters(sc, next(m["rho"] for ms in runs.values() for m in ms)),
        sensing_words(sc) + " " + actuation_words(sc) + " " + events_words(sc),
        "",
        "Truth residual (max over every step of every run of abs(q̈_MuJoCo − (f_truth + u))): "
        f"{number(residual, '.3g')} rad/s²; the truth rule, residual ≤ {tol:g} · max(1, |q̈|) "
        f"at every step: {verdict} the tolerance.",
        "",
        table(runs, _recorded(cmp)),
        *_tuned_only_lines(cmp),
        *_drift_lines(runs),
        *_one_seed(sc, seeds),
        "Diverged runs: "
        + ", ".join(f"{law} {_count(ms, 'diverged')}" for law, ms in runs.items()),
        "",
        *_flag_lines(sc, runs),
        *_warnings(runs),
        _fe_line(sc, runs),
        "",
        *_oracle_lines(sc, runs, orc),
        "",
        *_event_lines(sc, runs),
        *_band_lines(cmp),
        *_tuned_lines(cmp),
        *_fair_lines(cmp),
    ]
    if figures:
        lines += [f"## Figures (seed {seeds[0]})", ""]
        for p in figures:
            lines += [f"![{p.stem}]({p.name})", ""]
            if p.stem in CAPTIONS:
                lines += [f"*{CAPTIONS[p.stem]}*", ""]
    if record:
        lines += ["", "Recording: `recording.rrd` (open with `rerun recording.rrd`)."]
    return "\n".join(lines) + "\n"

"""`lbcl-mj reproduce`: run the paper's study and write its tables and figures."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from lbcl_mj.io import write_json, write_text
from lbcl_mj.report.figures import write_compare_figures, write_paper_figures
from lbcl_mj.report.paper import (
    DRIFTS,
    LAWS,
    PAPER_SCENARIOS,
    TRAJECTORIES,
    aggregate,
    scenario_file,
    wins,
)
from lbcl_mj.report.tables import markdown, summary_table, to_csv, to_json
from lbcl_mj.runs import environment
from lbcl_mj.scenario import load_scenario
from lbcl_mj.study import Job, run_jobs


def paper_jobs(folder: Path, seeds: list[int]) -> list[Job]:
    """4 experiments × 3 laws × seeds; the first seed keeps its series for the figures."""
    return [
        Job(str(scenario_file(folder, traj, drift)), law, seed, keep_series=(seed == seeds[0]))
        for seed in seeds
        for traj in TRAJECTORIES
        for drift in DRIFTS
        for law in LAWS
    ]


def reproduce(
    out: str | Path,
    seeds: list[int],
    workers: int | None = None,
    folder: Path = PAPER_SCENARIOS,
    progress=None,
) -> dict[str, Any]:
    """Run the study; write tables (md, csv, json) and Figs 1–4 into ``out``."""
    jobs = paper_jobs(Path(folder), seeds)
    results = run_jobs(jobs, workers, progress)
    metrics, series = {}, {}
    for job, res in zip(jobs, results, strict=True):
        traj, drift = _experiment(job)
        metrics[traj, drift, job.law, job.seed] = res["metrics"]
        if "series" in res:
            series[traj, drift, job.law] = res["series"]
    rows = aggregate(metrics)
    info = {
        "seeds": seeds,
        "alg1_beats_baseline_rms_f": wins(metrics, "alg1", "rms_f"),
        "alg2_beats_baseline_rms_f": wins(metrics, "alg2", "rms_f"),
        "wall_s_total": sum(m["wall_s"] for m in metrics.values()),
        "environment": environment(),
    }
    out = Path(out)
    t_delta = load_scenario(jobs[0].scenario).stack.t_delta
    figures = write_paper_figures(series, out, seeds[0], t_delta)
    for traj in TRAJECTORIES:  # the per-scenario figures of `lbcl-mj compare`, per experiment
        for drift in DRIFTS:
            runs = {law: series[traj, drift, law] for law in LAWS}
            sc = load_scenario(scenario_file(Path(folder), traj, drift))
            figures += write_compare_figures(
                runs,
                out / f"{drift}_{traj}",
                f"{drift} {traj}",
                sc.metrics.lambda_e,
                (sc.gain.lambda_min, sc.gain.lambda_max),
            )
    write_text(out / "tables.csv", to_csv(rows))
    write_json(out / "tables.json", {"summary": info, "rows": to_json(rows)})
    write_json(
        out / "runs.json",
        [
            {"trajectory": k[0], "drift": k[1], "law": k[2], "seed": k[3], **v}
            for k, v in metrics.items()
        ],
    )
    write_text(out / "tables.md", _document(rows, info))
    return {"summary": info, "rows": rows, "figures": figures}


def _experiment(job: Job) -> tuple[str, str]:
    drift, traj = Path(job.scenario).stem.split("_", 1)
    return traj, drift


def _document(rows: list[dict[str, Any]], info: dict[str, Any]) -> str:
    seeds = info["seeds"]
    which = (
        f"seed {seeds[0]}" if len(seeds) == 1 else f"median [IQR] over seeds {seeds[0]}–{seeds[-1]}"
    )
    return (
        "# Paper reproduction: Tables I and II\n\n"
        f"## Summary ({which}; the paper's printed value in parentheses)\n\n"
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

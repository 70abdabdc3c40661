"""`lbcl-mj stack-study`: does a history stack that keeps what excites make Algorithm 1
identify f? The two stack policies × the three laws on every paper and arm scenario.

Per scenario × policy × law, medians over seeds of: the largest λmin(ΣΦ′ᵢᵀΦ′ᵢ) of the stack
over the run, its largest rank (of ρ), the first time the FE condition λmin ≥ λ_e held (and in
how many seeds), ‖θ̂(T) − θ*‖ against both oracles — θ* fitted on Ω and the curve, and θ*_traj
fitted on the curve alone (identify/oracle.py) — and the function errors on and off the
trajectory with the two oracles' floors beside them. The oracles are the scenario's (fitted on
the window policy's scenario, cached): what any learner could know, not what this law learned.
The baseline reads no stack (γ1 = 0): its rows are the reference point, the same under both
policies. Writes ``stack_study.md``, ``stack_study.json`` and ``stack_study.csv``.
"""

from __future__ import annotations

import csv
import io
from pathlib import Path
from typing import Any

import numpy as np

from lbcl_mj import shipped
from lbcl_mj.identify.oracle import REGIONS, floors, training_set
from lbcl_mj.identify.oracle_cache import scenario_oracle
from lbcl_mj.io import write_json, write_text
from lbcl_mj.report.cells import number
from lbcl_mj.report.paper import LAWS
from lbcl_mj.scenario import load_scenario
from lbcl_mj.sim import build
from lbcl_mj.study import Job, run_jobs

POLICIES = ("window", "maxmin")
COLUMNS = (
    "policy",
    "law",
    "max λmin",
    "max rank",
    "FE (seeds, first t [s])",
    "‖θ̂−θ*‖",
    "‖θ̂−θ*_traj‖",
    "on",
    "off",
    "floor θ* on / off",
    "floor θ*_traj on / off",
)


def study_scenarios() -> list[Path]:
    """Every paper and arm scenario that ships."""
    root = shipped.scenarios()
    return sorted((root / "paper").glob("*.toml")) + sorted((root / "arm").glob("*.toml"))


def plan(scenarios: list[Path], seeds: list[int]) -> list[Job]:
    return [
        Job(str(path), law, seed, changes=(("stack.policy", policy),))
        for path in scenarios
        for policy in POLICIES
        for seed in seeds
        for law in LAWS
    ]


CURVE_POINTS = 2000  # states of the reference the floors are scored on
ORACLES = ("omega", "trajectory")  # the table's names of oracle.REGIONS


def scenario_oracles(path: Path) -> tuple[dict[str, np.ndarray], dict[str, tuple[float, float]]]:
    """The scenario's (as it ships) θ* on Ω + the curve and θ*_traj on the curve alone, and
    each one's floors: (RMS ‖f − Φ(·, θ*)‖ along the reference, e_OT off it), scored as a law
    is (oracle.floors)."""
    sc = load_scenario(path)
    setup = build(sc)
    try:
        thetas = {
            name: scenario_oracle(sc, setup, None, region)[0].theta
            for name, region in zip(ORACLES, REGIONS, strict=True)
        }
        X, F = training_set(setup, 0, CURVE_POINTS, np.random.default_rng(0))  # the curve only
        n = setup.net.n_out
        curve = {"q": X[:, :n], "qd": X[:, n:], "f": F}
        out = {}
        for name, theta in thetas.items():
            fl = floors(setup.net, theta, curve, setup.X_ot, setup.f_ot)
            out[name] = (fl["oracle_rms_f"], fl["oracle_rms_f_offtraj"])
        return thetas, out
    finally:
        setup.plant.close()


def per_run(res: dict[str, Any], thetas: dict[str, np.ndarray]) -> dict[str, Any]:
    """What the table needs of one run, with ‖θ̂(T) − θ*‖ for each oracle."""
    m = res["metrics"]
    out = {
        k: m[k]
        for k in (
            "stack_lambda_min_max",
            "stack_rank_max",
            "fe_time",
            "rms_f",
            "rms_f_offtraj",
            "rho",
        )
    }
    for name, theta in thetas.items():
        out[f"theta_distance_{name}"] = float(np.linalg.norm(res["theta_final"] - theta))
    return out


def stack_study(
    out: str | Path,
    seeds: list[int],
    workers: int | None = None,
    scenarios: list[Path] | None = None,
    progress=None,
) -> dict[str, Any]:
    scenarios = scenarios or study_scenarios()
    fits = {str(p): scenario_oracles(p) for p in scenarios}
    jobs = plan(scenarios, seeds)
    results = run_jobs(jobs, workers, progress)
    rows: dict[tuple[str, str, str], list[dict[str, Any]]] = {}
    for job, res in zip(jobs, results, strict=True):
        key = (job.scenario, dict(job.changes)["stack.policy"], job.law)
        rows.setdefault(key, []).append(per_run(res, fits[job.scenario][0]))
    floors_ = {name: fit[1] for name, fit in fits.items()}
    out = Path(out)
    write_json(
        out / "stack_study.json",
        [
            {"scenario": k[0], "policy": k[1], "law": k[2], "seeds": seeds, "runs": v}
            for k, v in rows.items()
        ],
    )
    write_text(out / "stack_study.csv", _csv(rows))
    text = document(rows, floors_, scenarios, seeds)
    write_text(out / "stack_study.md", text)
    return {"rows": rows, "floors": floors_, "markdown": text}


def _median(ms: list[dict[str, Any]], key: str) -> float:
    vals = [m[key] for m in ms if m[key] is not None]
    return float(np.median(vals)) if vals else float("nan")


def _line(policy: str, law: str, ms: list[dict[str, Any]], fl: dict) -> str:
    fe = [m["fe_time"] for m in ms if m["fe_time"] is not None]
    fe_cell = f"{len(fe)}/{len(ms)}" + (f", {np.median(fe):.3g}" if fe else "")
    stack = law != "baseline"
    cells = [
        policy,
        law,
        number(_median(ms, "stack_lambda_min_max"), ".2e") if stack else "n/a",
        f"{number(_median(ms, 'stack_rank_max'), '.0f')} / {ms[0]['rho']}" if stack else "n/a",
        fe_cell if stack else "n/a",
        number(_median(ms, "theta_distance_omega"), ".3g"),
        number(_median(ms, "theta_distance_trajectory"), ".3g"),
        number(_median(ms, "rms_f"), ".3g"),
        number(_median(ms, "rms_f_offtraj"), ".3g"),
        " / ".join(number(x, ".3g") for x in fl["omega"]),
        " / ".join(number(x, ".3g") for x in fl["trajectory"]),
    ]
    return "| " + " | ".join(cells) + " |"


def document(rows, floors_, scenarios: list[Path], seeds: list[int]) -> str:
    k = len(seeds)
    lines = [
        "# History-stack policies: window (the paper's) and maxmin",
        "",
        f'Medians over {k} seed{"s" * (k > 1)} ({seeds[0]}–{seeds[-1]}). "on" / "off": '
        "RMS ‖f − f̂‖ along the run / RMS of e_OT(t) off it [rad/s²]; floors: Φ(·, θ*) "
        "along the reference and off it. FE: seeds in which λmin ≥ λ_e held at some "
        "time, and the median first time. The baseline has no stack (n/a).",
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
                lines.append(_line(policy, law, ms, floors_[str(path)]))
        lines.append("")
    return "\n".join(lines)


def _csv(rows) -> str:
    buf = io.StringIO()
    w = csv.writer(buf)
    keys = (
        "stack_lambda_min_max",
        "stack_rank_max",
        "theta_distance_omega",
        "theta_distance_trajectory",
        "rms_f",
        "rms_f_offtraj",
    )
    w.writerow(["scenario", "policy", "law", *(f"median_{k}" for k in keys)])
    for (sc, policy, law), ms in rows.items():
        w.writerow([sc, policy, law, *(repr(_median(ms, k)) for k in keys)])
    return buf.getvalue()

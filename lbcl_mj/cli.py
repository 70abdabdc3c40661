"""Command line: ``lbcl-mj run | reproduce | compare | sweep | regress | check-truth``.

Exit status: 0 done; 2 bad input (one line naming the file and key: a bad scenario, a model
the intake refuses, a missing file, a wrong θ̂(0)); 3 a run diverged (its partial metrics are
written, ``diverged: true``); 4 the truth does not describe the plant (a run's residual
max|q̈_MuJoCo − (f + u)| exceeded ``metrics.truth_tolerance``: its results are written with
``truth_valid: false`` and are not a valid score; for ``check-truth``, the check failed);
130 interrupted (Ctrl-C; what was done is written). Divergence outranks an invalid truth.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

from lbcl_mj.errors import ConfigError, LbclError
from lbcl_mj.laws import LAWS
from lbcl_mj.report.warnings import invalid_truth, worse_than_zero

DEFAULT_ARM = Path(__file__).resolve().parents[1] / "models" / "scene_arm2dof.xml"


def _seed_list(text: str) -> list[int]:
    """``K`` → seeds 0..K-1; ``A:B`` → A..B-1."""
    try:
        if ":" in text:
            a, b = (int(p) for p in text.split(":"))
            seeds = list(range(a, b))
        else:
            seeds = list(range(int(text)))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected K or A:B, got {text!r}") from None
    if not seeds or seeds[0] < 0:
        raise argparse.ArgumentTypeError(f"no non-negative seeds in {text!r}")
    return seeds


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="lbcl-mj", description=__doc__.splitlines()[0])
    sub = p.add_subparsers(dest="command", required=True)
    r = sub.add_parser("run", help="run one scenario with one law")
    r.add_argument("scenario", type=Path)
    r.add_argument("--law", choices=sorted(LAWS), help="override the scenario's law")
    r.add_argument("--seed", type=int, help="seed of θ̂(0) ~ U (default: the scenario's)")
    r.add_argument("--theta0", type=Path, help="θ̂(0) from a .npy of length ρ (overrides --seed)")
    r.add_argument("--out", type=Path, help="output folder (default: out/runs/NAME_LAW_sSEED)")
    r.add_argument("--rrd", type=Path, help="also write a Rerun recording to this .rrd file")
    q = sub.add_parser("reproduce", help="regenerate the paper's Tables I and II and Figs 1–4")
    q.add_argument("--seeds", type=_seed_list, default=[0], help="K (seeds 0..K-1) or A:B")
    q.add_argument("--out", type=Path, default=Path("out/paper"))
    q.add_argument("--workers", type=int, default=None, help="processes (default: CPU count)")
    c = sub.add_parser("compare", help="the three laws on one scenario, as a report")
    c.add_argument("scenario", type=Path)
    c.add_argument("--seeds", type=_seed_list, default=[0], help="K (seeds 0..K-1) or A:B")
    c.add_argument("--out", type=Path, help="output folder (default: out/compare/NAME)")
    c.add_argument("--workers", type=int, default=None, help="processes (default: CPU count)")
    c.add_argument("--no-rrd", action="store_true", help="skip the Rerun recording")
    w = sub.add_parser("sweep", help="every scenario × law × seed; resumable; aggregated")
    w.add_argument("scenarios", type=Path, nargs="+")
    w.add_argument("--laws", default="alg1,alg2,baseline", help="comma-separated laws")
    w.add_argument("--seeds", type=_seed_list, default=[0], help="K (seeds 0..K-1) or A:B")
    w.add_argument("--workers", type=int, default=None, help="processes (default: CPU count)")
    w.add_argument(
        "--dask", metavar="ADDRESS", help="'local' (a LocalCluster) or a scheduler address"
    )
    w.add_argument("--out", type=Path, required=True)
    g = sub.add_parser("regress", help="the regression setting of Sec. II: NLR laws, gradient")
    g.add_argument("scenario", type=Path)
    g.add_argument("--seeds", type=_seed_list, default=[0], help="K or A:B (default: seed 0)")
    g.add_argument("--out", type=Path, default=Path("out/regression"))
    t = sub.add_parser("check-truth", help="Pinocchio's f + u against MuJoCo's q̈ on a model")
    t.add_argument("model", type=Path, nargs="?", default=DEFAULT_ARM)
    t.add_argument("--tol", type=float, default=1e-9, help="largest accepted residual [rad/s²]")
    t.add_argument("--states", type=int, default=200, help="random states to check")
    t.add_argument(
        "--qd-max",
        type=float,
        default=3.0,
        help="velocity box |q̇| ≤ QD_MAX of the random states [rad/s or m/s]",
    )
    t.add_argument("--u-max", type=float, default=20.0, help="random |u| ≤ U_MAX [rad/s²]")
    t.add_argument("--duration", type=float, default=10.0, help="length of the run checked [s]")
    return p


def _progress(i: int, n: int, job) -> None:
    print(
        f"\r[{i}/{n}] {Path(job.scenario).stem} {job.law} seed {job.seed}   ",
        end="",
        file=sys.stderr,
        flush=True,
    )
    if i == n:
        print(file=sys.stderr)


TRUTH_INVALID = 4


def _notes(sc) -> None:
    for note in sc.notes:
        print(f"lbcl-mj: {note}", file=sys.stderr)


def _truth_line(m: dict) -> str:
    ok = "≤" if m["truth_valid"] else ">"
    return f"truth residual {m['truth_residual_max']:.3g} rad/s² ({ok} {m['truth_tolerance']:g})"


def cmd_run(args: argparse.Namespace) -> int:
    from lbcl_mj.runs import load_theta0, run, run_record, write_run
    from lbcl_mj.scenario import load_scenario
    from lbcl_mj.sim import build_network

    sc = load_scenario(args.scenario)
    _notes(sc)
    law = args.law or sc.law
    seed = sc.seed if args.seed is None else args.seed
    theta0, source = None, f"uniform, seed {seed}"
    if args.theta0 is not None:
        theta0 = load_theta0(args.theta0, build_network(sc, len(sc.initial.q)).rho)
        source, seed = str(args.theta0), None
    result, theta0 = run(sc, law, seed, theta0)
    out = args.out or Path("out/runs") / f"{sc.name}_{law}_s{seed if seed is not None else 'file'}"
    write_run(out, run_record(sc, law, seed, result, source), result, theta0)
    if args.rrd:
        from lbcl_mj.plant import load_model
        from lbcl_mj.report.recording import write_recording

        write_recording(args.rrd, {law: (load_model(sc.model_path()), result.series)})
    m = result.metrics
    print(
        f"{sc.name} [{law}] rms_e={m['rms_e']:.4g} rad  rms_u={m['rms_u']:.4g}  "
        f"rms_f={m['rms_f']:.4g} (rel {m['rel_f']:.3g})  rms_f_offtraj={m['rms_f_offtraj']:.4g} "
        f"(rel {m['rel_f_offtraj']:.3g})  {_truth_line(m)}  wall={m['wall_s']:.2f} s  "
        f"→ {out}/results.json"
    )
    for warning in worse_than_zero(law, m):
        print(f"lbcl-mj: warning: {warning}", file=sys.stderr)
    done = f"after {m['steps']} of {m['steps_planned']} steps"
    if result.interrupted:
        print(f"interrupted {done}; the metrics and recording so far are written", file=sys.stderr)
        return 130
    if result.diverged:
        print(f"diverged {done}: {result.reason}", file=sys.stderr)
        return 3
    if not m["truth_valid"]:
        print(f"lbcl-mj: the {_truth_line(m)}: MuJoCo's plant is not ẍ = f + u with this truth, "
              "so the f-errors are not a valid score (truth_valid: false); `lbcl-mj check-truth "
              f"{sc.model_path()}` says why", file=sys.stderr)  # fmt: skip
        return TRUTH_INVALID
    return 0


def cmd_reproduce(args: argparse.Namespace) -> int:
    from lbcl_mj.report.reproduce import reproduce

    res = reproduce(args.out, args.seeds, args.workers, progress=_progress)
    print((Path(args.out) / "tables.md").read_text(encoding="utf-8"))
    print(
        f"wrote {args.out}/tables.md, tables.csv, tables.json, runs.json and "
        f"{len(res['figures'])} figures"
    )
    return 0


def cmd_compare(args: argparse.Namespace) -> int:
    from lbcl_mj.report.compare import compare
    from lbcl_mj.scenario import load_scenario

    sc = load_scenario(args.scenario)
    _notes(sc)
    out = args.out or Path("out/compare") / sc.name
    res = compare(args.scenario, out, args.seeds, args.workers, not args.no_rrd, _progress)
    print((out / "report.md").read_text(encoding="utf-8"))
    print(f"wrote {out}/report.md, results.json, results.csv, {len(res['figures'])} figures"
          + ("" if args.no_rrd else ", recording.rrd"))  # fmt: skip
    return _invalid_exit([m for ms in res["runs"].values() for m in ms])


def _invalid_exit(metrics: list[dict]) -> int:
    """4 (and one line) when any run's truth residual exceeded its tolerance, else 0."""
    bad = [m for m in metrics if not m.get("truth_valid", True)]
    if not bad:
        return 0
    worst = max(m["truth_residual_max"] for m in bad)
    print(f"lbcl-mj: {invalid_truth(len(bad), len(metrics), worst)}", file=sys.stderr)
    return TRUTH_INVALID


def cmd_sweep(args: argparse.Namespace) -> int:
    from lbcl_mj.report.aggregate import write_summary
    from lbcl_mj.sweep import load_results, plan, sweep

    laws = [x for x in args.laws.split(",") if x]
    unknown = sorted(set(laws) - set(LAWS))
    if unknown or not laws:
        raise ConfigError(f"--laws: unknown law(s) {unknown}; expected some of {sorted(LAWS)}")
    jobs = plan(args.scenarios, laws, args.seeds)
    counts = sweep(jobs, args.out, args.workers, args.dask)
    results = load_results(jobs, args.out)
    text = write_summary(results, args.out)
    print(text)
    print(
        f"{counts['ran']} runs done now, {counts['skipped']} found finished; "
        f"{len(results)}/{counts['total']} results in {args.out}/runs"
    )
    return _invalid_exit(list(results.values()))


def cmd_regress(args: argparse.Namespace) -> int:
    from lbcl_mj.report.regression import write_regression

    res = write_regression(args.scenario, args.out, args.seeds)
    print(f"wrote {args.out}/report.md, results.json, regression_errors.png "
          f"({len(args.seeds)} seeds × {len(res['runs'])} laws)")  # fmt: skip
    return 0


def cmd_check_truth(args: argparse.Namespace) -> int:
    from lbcl_mj.plant.check import check_along_run, check_random_states

    rand = check_random_states(args.model, args.states, qd_max=args.qd_max, u_max=args.u_max)
    along = check_along_run(args.model, args.duration)
    worst = max(rand.residual, along.residual)
    print(f"{args.model}: max |q̈_MuJoCo − (f_Pinocchio + u)| = {rand.residual:.3g} rad/s² on "
          f"{args.states} random states inside the joint ranges (|q̇| ≤ {args.qd_max:g}, "
          f"|u| ≤ {args.u_max:g}), {along.residual:.3g} rad/s² along a {args.duration:g} s run; "
          f"tolerance {args.tol:g}: {'OK' if worst <= args.tol else 'FAILED'}")  # fmt: skip
    for label, check in (("random states", rand), ("the run", along)):
        if check.residual > args.tol:
            print(
                f"  worst of {label}: q = {np.round(check.q, 4).tolist()}, "
                f"q̇ = {np.round(check.qd, 4).tolist()}, u = {np.round(check.u, 3).tolist()}"
            )
            for reason in check.reasons:
                print(f"    because {reason}")
    return 0 if worst <= args.tol else TRUTH_INVALID


def main(argv: list[str] | None = None) -> int:
    args = _parser().parse_args(argv)
    try:
        commands = {"run": cmd_run, "reproduce": cmd_reproduce, "compare": cmd_compare,
                    "check-truth": cmd_check_truth, "regress": cmd_regress,
                    "sweep": cmd_sweep}  # fmt: skip
        return commands[args.command](args)
    except LbclError as exc:
        print(f"lbcl-mj: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("lbcl-mj: interrupted; files written so far are complete", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())

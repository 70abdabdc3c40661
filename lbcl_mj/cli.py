"""Command line: ``lbcl-mj run | reproduce | compare | sweep | regress | check-truth``.

Errors the user can fix (bad scenario, missing file, wrong θ̂(0)) print one line naming the
file and key and exit with status 2; a diverged run is not an error: it writes its partial
metrics with ``diverged: true`` and exits with status 3 so scripts can tell.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from lbcl_mj.errors import ConfigError, LbclError
from lbcl_mj.laws import LAWS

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


def cmd_run(args: argparse.Namespace) -> int:
    from lbcl_mj.runs import load_theta0, run, run_record, write_run
    from lbcl_mj.scenario import load_scenario
    from lbcl_mj.sim import build_network

    sc = load_scenario(args.scenario)
    law = args.law or sc.law
    seed = sc.seed if args.seed is None else args.seed
    theta0, source = None, f"uniform, seed {seed}"
    if args.theta0 is not None:
        theta0 = load_theta0(args.theta0, build_network(sc).rho)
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
        f"rms_f={m['rms_f']:.4g}  rms_f_offtraj={m['rms_f_offtraj']:.4g}  "
        f"wall={m['wall_s']:.2f} s  → {out}/results.json"
    )
    done = f"after {m['steps']} of {m['steps_planned']} steps"
    if result.interrupted:
        print(f"interrupted {done}; the metrics and recording so far are written", file=sys.stderr)
        return 130
    if result.diverged:
        print(f"diverged {done}: {result.reason}", file=sys.stderr)
        return 3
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

    out = args.out or Path("out/compare") / load_scenario(args.scenario).name
    res = compare(args.scenario, out, args.seeds, args.workers, not args.no_rrd, _progress)
    print((out / "report.md").read_text(encoding="utf-8"))
    print(f"wrote {out}/report.md, results.json, results.csv, {len(res['figures'])} figures"
          + ("" if args.no_rrd else ", recording.rrd"))  # fmt: skip
    return 0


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
    return 0


def cmd_regress(args: argparse.Namespace) -> int:
    from lbcl_mj.report.regression import write_regression

    res = write_regression(args.scenario, args.out, args.seeds)
    print(f"wrote {args.out}/report.md, results.json, regression_errors.png "
          f"({len(args.seeds)} seeds × {len(res['runs'])} laws)")  # fmt: skip
    return 0


def cmd_check_truth(args: argparse.Namespace) -> int:
    from lbcl_mj.plant.check import residual_along_run, residual_random_states

    rand = residual_random_states(args.model, args.states)
    along = residual_along_run(args.model, args.duration)
    worst = max(rand, along)
    print(f"{args.model}: max |q̈_MuJoCo − (f_Pinocchio + u)| = {rand:.3g} rad/s² on "
          f"{args.states} random states, {along:.3g} rad/s² along a {args.duration:g} s run; "
          f"tolerance {args.tol:g}: {'OK' if worst <= args.tol else 'FAILED'}")  # fmt: skip
    return 0 if worst <= args.tol else 1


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

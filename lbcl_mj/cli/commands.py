"""The commands: ``lbcl-mj run | reproduce | compare | sweep | regress | check-truth``.

Exit status: 0 done; 2 bad input (one line naming the file and key: a bad scenario, a model
the intake refuses, a missing file, a wrong θ̂(0)); 3 a run diverged (its partial metrics are
written, ``diverged: true``); 4 the truth does not describe the plant (a run's residual
max|q̈_MuJoCo − (f + u)| exceeded ``metrics.truth_tolerance``: its results are written with
``truth_valid: false`` and are not a valid score; for ``check-truth``, the check failed);
130 interrupted (Ctrl-C; what was done is written). Divergence outranks an invalid truth.
"""

from __future__ import annotations

import argparse
import contextlib
import inspect
import sys
import time
from collections.abc import Iterator
from importlib import import_module
from pathlib import Path

import numpy as np

from lbcl_mj import shipped
from lbcl_mj.cli.studies import STUDIES
from lbcl_mj.errors import ConfigError
from lbcl_mj.io import check_output_dir, check_output_file, make_output_dir
from lbcl_mj.report.cells import number
from lbcl_mj.report.warnings import invalid_truth, worse_than_zero
from lbcl_mj.scenario.budget import check_oracle_budget
from lbcl_mj.scoring.verdict import verdict


class Progress:
    """``[i/n] what … ETA 1 min 20 s`` on one stderr line, rewritten after every job (the ETA
    from the mean time per job so far) — or, when stderr is no terminal (a file, a pipe, CI),
    one line per job, so a log reads as a list."""

    def __init__(self) -> None:
        self.t0: float | None = None

    def __call__(self, i: int, n: int, job) -> None:
        now = time.perf_counter()
        if self.t0 is None or i <= 1:
            self.t0 = now
        left = (now - self.t0) / max(i - 1, 1) * (n - i) if i > 1 else None
        eta = f"  ETA {_duration(left)}" if left is not None and i < n else ""
        what = job if isinstance(job, str) else _job_words(job)
        if not sys.stderr.isatty():
            print(f"[{i}/{n}] {what}{eta}", file=sys.stderr, flush=True)
            return
        print(f"\r[{i}/{n}] {what}{eta}    ", end="", file=sys.stderr, flush=True)
        if i == n:
            print(file=sys.stderr)


def _job_words(job) -> str:
    """A job as the progress line names it: scenario, law, seed and its variant (≤ 90 chars);
    a task that is no run (an oracle fit) by its own words."""
    if not hasattr(job, "law"):
        return job.describe()
    text = f"{Path(job.scenario).stem} {job.law} seed {job.seed}"
    text += "".join(f", {k.split('.')[-1]}={v}" for k, v in getattr(job, "changes", ()))
    return text if len(text) <= 90 else text[:89] + "…"


def _duration(seconds: float) -> str:
    if seconds < 60:
        return f"{seconds:.0f} s"
    return f"{int(seconds // 60)} min {seconds % 60:02.0f} s"


_progress = Progress()  # the progress line of the jobs of one command


def _quiet(args: argparse.Namespace):
    """The progress callback: none with -q."""
    return None if getattr(args, "quiet", False) else _progress


def _changes(args: argparse.Namespace) -> dict:
    """--set KEY=VALUE … and --duration T, as load_scenario's changes."""
    return dict(getattr(args, "changes", None) or [])  # in command-line order: the later wins


TRUTH_INVALID = 4


@contextlib.contextmanager
def _executing(args: argparse.Namespace, out: Path, files: tuple[str, ...] = ()) -> Iterator:
    """--workers and --dask as a studies/jobs.Execution keeping finished jobs in OUT/jobs
    (a rerun resumes from them); a bad or unreachable --dask, or an output folder where one of
    the ``files`` the command writes is taken by a folder, stops here, before OUT is made."""
    from lbcl_mj.studies.cluster import reach_dask
    from lbcl_mj.studies.jobs import Execution
    from lbcl_mj.studies.store import FOLDER

    check_output_dir(out, "--out", files)
    client = reach_dask(args.dask)
    make_output_dir(out, "--out")
    args.store = Path(out) / FOLDER  # named by the interrupt's message (cli/__init__.py)
    ex = Execution(workers=args.workers, dask=args.dask, client=client, store=args.store)
    try:
        yield ex
    finally:
        if client is not None:
            client.close()
    if ex.tally["found"]:
        print(
            f"resumed: {ex.tally['found']} runs found finished in {args.store}, "
            f"{ex.tally['ran']} run now (delete the folder to run afresh)"
        )


def _notes(sc, args: argparse.Namespace | None = None) -> None:
    if args is not None and args.quiet:
        return
    for note in sc.notes:
        print(f"lbcl-mj: {note}", file=sys.stderr)


def num(x, fmt: str = ".4g") -> str:
    """A number for the console; "n/a" for an undefined one (None, NaN)."""
    return number(x, fmt)


def _truth_line(m: dict) -> str:
    ok = "≤" if m["truth_valid"] else ">"
    value = num(m["truth_residual_max"], ".3g")
    rel = num(m.get("truth_residual_rel_max"), ".3g")
    return f"truth residual {value} rad/s² ({rel} of max(1, |q̈|), {ok} {m['truth_tolerance']:g})"


def _flags(m: dict, allow_gap: bool = False) -> list[str]:
    """The console's flags of one run: saturation, tracking failure, integration gap."""
    out = []
    if m.get("saturated_steps"):
        out.append(
            f"saturated: {m['saturated_steps']} of {m['steps']} control steps "
            f"({100 * m['saturated_share']:.1f} %) hit the motors' limits"
        )
    if m.get("tracking_failed"):
        out.append(
            f"tracking failed: RMS ‖e‖ = {num(m['rms_e'])} rad is {m['tracking_ratio']:.2f}× the "
            "reference's RMS size (failed above 0.5×)"
        )
    if m.get("integration_valid") is False:
        word = "allowed (--allow-integration-gap)" if allow_gap else "integration_valid: false"
        out.append(
            f"integration gap: max |Δq̇/dt − q̈| = {num(m['integration_gap_max'], '.3g')} rad/s² "
            f"({num(m['integration_gap_rel_max'], '.3g')} of max(1, |q̈|) > "
            f"{m['integration_tolerance']:g}; {word}): {m['integration_cause']}"
        )
    return out


def cmd_run(args: argparse.Namespace) -> int:
    from lbcl_mj.runs import RUN_FILES, load_theta0, run, run_record, write_run
    from lbcl_mj.scenario import load_scenario
    from lbcl_mj.sim import build_network

    sc = load_scenario(args.scenario, _changes(args))
    law = args.law or sc.law
    seed = sc.seed if args.seed is None else args.seed
    theta0, source = None, f"uniform, seed {seed}"
    if args.theta0 is not None:
        theta0 = load_theta0(args.theta0, build_network(sc, len(sc.initial.q)).rho)
        source, seed = str(args.theta0), None
    out = args.out or Path("out/runs") / f"{sc.name}_{law}_s{seed if seed is not None else 'file'}"
    check_output_dir(out, "--out", RUN_FILES)
    if args.rrd:
        check_output_file(args.rrd, "--rrd")
    make_output_dir(out, "--out")  # every input checked: now create, before computing
    _notes(sc, args)
    result, theta0 = run(sc, law, seed, theta0)
    write_run(out, run_record(sc, law, seed, result, source), result, theta0)
    if args.rrd:
        from lbcl_mj.plant import load_model
        from lbcl_mj.report.recording import levels_of, write_recording

        model = load_model(sc.model_path())
        from lbcl_mj.report.compare import event_marks

        write_recording(
            args.rrd,
            {law: (model, result.series)},
            levels_of(sc),
            name=f"{sc.name}, {law}, seed {seed}",
            events=event_marks(sc),
        )
    m = result.metrics
    print(
        f"{sc.name} [{law}] rms_e={num(m['rms_e'])} rad  rms_u={num(m['rms_u'])}  "
        f"rms_f={num(m['rms_f'])} (rel {num(m['rel_f'], '.3g')})  rms_f_offtraj="
        f"{num(m['rms_f_offtraj'])} (rel {num(m['rel_f_offtraj'], '.3g')})  {_truth_line(m)}  "
        f"wall={m['wall_s']:.2f} s  → {out}/results.json"
    )
    print(f"verdict: {verdict(m)}")
    if args.verbose:
        print(f"compile {m['compile_s']:.1f} s, loop {m['wall_s']:.2f} s", file=sys.stderr)
    if "event_t" in m:
        settled, dip = m["event_settled_s"], m["event_first_dip_s"]
        if m["event_nothing_to_recover"]:
            words = "no learning to recover (the error before was within 10 % of f̂ ≡ 0's)"
        else:
            words = (f"settled in {settled:.3g} s" if settled is not None else "not settled") + (
                f", first dip at {dip:.3g} s" if dip is not None else ", never back within 20 %"
            )
        print(
            f"after the event at t = {m['event_t']:g} s: RMS ‖f − f̂‖ {num(m['event_f_before'])} "
            f"(5 s before) → peak {num(m['event_f_peak'])} → {num(m['event_f_after'])} (last "
            f"5 s); {words}"
        )
    for warning in worse_than_zero(law, m):
        print(f"lbcl-mj: warning: {warning}", file=sys.stderr)
    for flag in _flags(m, args.allow_integration_gap):
        print(f"lbcl-mj: {flag}", file=sys.stderr)
    done = f"after {m['steps']} of {m['steps_planned']} steps"
    if result.interrupted:
        print(f"interrupted {done}; the metrics and recording so far are written", file=sys.stderr)
        return 130
    if result.diverged:
        print(f"diverged {done}: {result.reason}", file=sys.stderr)
        return 3
    if not m["truth_valid"]:
        print(
            f"lbcl-mj: the {_truth_line(m)}: MuJoCo's plant is not ẍ = f + u with this truth, "
            "so the f-errors are not a valid score (truth_valid: false); `lbcl-mj check-truth "
            f"{sc.model_path()}` says why",
            file=sys.stderr,
        )
        return TRUTH_INVALID
    if not m["integration_valid"] and not args.allow_integration_gap:
        return TRUTH_INVALID  # the plant is not the f scored (the flag above says why)
    return 0


def cmd_reproduce(args: argparse.Namespace) -> int:
    from lbcl_mj.report.tables import write_reproduction
    from lbcl_mj.studies.reproduce import reproduce

    files = ("tables.md", "tables.csv", "tables.json", "runs.json")
    with _executing(args, args.out, files) as ex:
        rep = reproduce(
            args.seeds, ex, args.scenarios, progress=_quiet(args), changes=_changes(args)
        )
    figures = write_reproduction(rep, args.out)
    if not args.quiet:
        print((Path(args.out) / "tables.md").read_text(encoding="utf-8"))
    print(
        f"wrote {args.out}/tables.md, tables.csv, tables.json, runs.json and {len(figures)} figures"
    )
    return 0


def _report_modules() -> None:
    """Load what the comparison's report needs (matplotlib, Rerun: seconds of imports),
    with the figures' fonts ready for the processes that will draw them: done while the
    comparison's pool runs, on this otherwise waiting process."""
    import lbcl_mj.report.compare  # noqa: F401  (what write_comparison needs, loaded)
    from lbcl_mj.report.figures import warm_fonts

    warm_fonts()


def cmd_compare(args: argparse.Namespace) -> int:
    from lbcl_mj.phases import Phases
    from lbcl_mj.scenario import load_scenario
    from lbcl_mj.studies.compare import compare

    changes = _changes(args)
    sc = load_scenario(args.scenario, changes)
    check_oracle_budget(sc, len(sc.initial.q), sc.source)
    if args.record:  # checked before any run: a record the command cannot write is no record
        from lbcl_mj.studies.record import MIN_SEEDS

        if len(args.seeds) < MIN_SEEDS:
            raise ConfigError(
                f"--record keeps a multi-seed record: give --seeds {MIN_SEEDS} or more "
                f"(got {len(args.seeds)})"
            )
        if changes:
            raise ConfigError("--record keeps the scenario file's record: not with --set")
        if args.laws:
            raise ConfigError("--record keeps every law's record: not with --laws")
    out = Path(args.out or Path("out/compare") / sc.name)
    from lbcl_mj.report.compare import FILES

    with _executing(args, out, FILES) as ex:
        _notes(sc, args)
        phases = Phases(None if args.quiet else sys.stderr, verbose=args.verbose)
        cmp = compare(
            args.scenario,
            args.seeds,
            ex,
            _quiet(args),
            phases,
            laws=tuple(args.laws) if args.laws else None,
            changes=changes,
            meanwhile=_report_modules,
            dither_off=args.dither_off,
        )
    from lbcl_mj.report.compare import write_comparison  # loaded meanwhile

    figures = write_comparison(cmp, out, not args.no_rrd, phases, args.workers)
    if args.record:
        from lbcl_mj.studies.record import write_record

        print(f"wrote the scenario's record {write_record(cmp, cmp.code)}")
    if args.verbose:
        print((out / "report.md").read_text(encoding="utf-8"))
    elif not args.quiet:
        from lbcl_mj.report.compare import summary

        print(summary(cmp, out))
    else:
        from lbcl_mj.report.compare import headline

        print(headline(cmp))
    print(
        f"wrote {out}/report.md, results.json, results.csv, {len(figures)} figures"
        + ("" if args.no_rrd else ", recording.rrd")
    )
    print(phases.summary())
    return _comparator_exit(cmp.oracle.get("rls")) or _invalid_exit(
        [m for ms in cmp.runs.values() for m in ms]
    )


DIVERGED = 3


def _comparator_exit(rls: dict | None) -> int:
    """3 (and one line each) when the rigid-body comparator diverged (identify/rls.py)."""
    from lbcl_mj.report.warnings import comparator_divergence

    bad = [kind for kind in ("observer", "exact") if rls and rls[kind].get("diverged")]
    for kind in bad:
        print(
            f"lbcl-mj: the rigid-body comparator diverged ({kind} q̈): "
            f"{comparator_divergence(rls[kind])}",
            file=sys.stderr,
        )
    return DIVERGED if bad else 0


def _invalid_exit(metrics: list[dict]) -> int:
    """4 (and one line each) when any run broke the truth rule or the integration rule."""
    bad = [m for m in metrics if not m.get("truth_valid", True)]
    gaps = [m for m in metrics if m.get("integration_valid") is False]
    if bad:
        worst = max(m["truth_residual_max"] for m in bad)
        print(f"lbcl-mj: {invalid_truth(len(bad), len(metrics), worst)}", file=sys.stderr)
    if gaps:
        print(
            f"lbcl-mj: {len(gaps)} of {len(metrics)} runs break the integration rule: "
            f"{gaps[0].get('integration_cause')}",
            file=sys.stderr,
        )
    return TRUTH_INVALID if bad or gaps else 0


SOME_FAILED = 5


def cmd_sweep(args: argparse.Namespace) -> int:
    from lbcl_mj.report.summary import write_summary
    from lbcl_mj.studies.cluster import check_dask_address, reach_dask
    from lbcl_mj.studies.sweep import load_failures, load_results, plan, sweep, unmodified_paper

    check_dask_address(args.dask)
    jobs = plan(args.scenarios, args.laws, args.seeds, _changes(args))
    check_output_dir(args.out, "--out", ("summary.md", "summary.csv", "summary.json"))
    client = reach_dask(args.dask)  # before the folder: an unreachable one leaves nothing
    make_output_dir(args.out, "--out")
    try:
        counts = sweep(jobs, args.out, args.workers, args.dask, client=client)
    finally:
        if client is not None:
            client.close()  # (idempotent: the sweep closes it when it used it)
    if counts.interrupted:
        print(
            f"\nlbcl-mj: interrupted: {counts.ran} runs finished now and kept "
            f"({counts.skipped} before), {counts.left} left; rerun the same command to "
            "resume",
            file=sys.stderr,
        )
        return 130
    results, failures = load_results(jobs, args.out), load_failures(jobs, args.out)
    text = write_summary(results, args.out, frozenset(unmodified_paper(jobs)), failures)
    if not args.quiet:
        print(text)
    print(
        f"{counts.ran} runs done now, {counts.skipped} found finished, {len(failures)} failed; "
        f"{len(results)}/{counts.total} results in {args.out}/runs"
    )
    if failures:
        print(
            f"lbcl-mj: {len(failures)} runs failed (listed in the summary); rerun the same "
            "command to retry them",
            file=sys.stderr,
        )
        return SOME_FAILED
    return _invalid_exit(list(results.values()))


def cmd_regress(args: argparse.Namespace) -> int:
    from lbcl_mj.report.regression import write_regression
    from lbcl_mj.scenario import load_scenario
    from lbcl_mj.studies.regression import regression_study

    changes = _changes(args)
    load_scenario(args.scenario, changes)  # refused before the folder is made
    make_output_dir(args.out, "--out")
    reg = regression_study(args.scenario, args.seeds, changes, _quiet(args))
    write_regression(reg, args.out)
    print(
        f"wrote {args.out}/report.md, results.json, regression_errors.png "
        f"({len(args.seeds)} seeds × {len(reg.runs)} laws)"
    )
    return 0


def cmd_check_truth(args: argparse.Namespace) -> int:
    from lbcl_mj.cli.args import DEFAULT_ARM
    from lbcl_mj.scenario import load_scenario
    from lbcl_mj.studies.check_truth import check_truth

    sc = None if args.scenario is None else load_scenario(args.scenario)
    if sc is not None:
        if sc.plant.kind != "arm":
            raise ConfigError(f"{args.scenario}: plant.kind = {sc.plant.kind!r}: not an arm")
        given, own = args.model, Path(sc.model_path()).resolve()
        if given is not None and Path(given).resolve() != own:
            raise ConfigError(
                f"--scenario {args.scenario} runs {shipped.display(own)}, not {given}: give one"
            )
        args.model = str(own)
    elif args.model is None:
        args.model = DEFAULT_ARM
    rand, along, gap = check_truth(
        args.model,
        states=args.states,
        qd_max=args.qd_max,
        u_max=args.u_max,
        duration=args.duration,
        scenario=sc,
    )
    worst = max(rand.relative, along.relative)
    if sc is None:
        run_words = f"a {args.duration:g} s run"
    else:
        run_words = f"{sc.name}'s own run ({min(args.duration, sc.sim.duration):g} s, its physics)"
    print(
        f"{shipped.display(args.model)}: max |q̈_MuJoCo − (f_Pinocchio + u)| = "
        f"{rand.residual:.3g} rad/s² "
        f"({rand.relative:.3g} of max(1, |q̈|)) on {args.states} random states inside the "
        f"joint ranges (|q̇| ≤ {args.qd_max:g}, |u| ≤ {args.u_max:g}), {along.residual:.3g} "
        f"rad/s² ({along.relative:.3g}) along {run_words}; the truth rule, "
        f"residual ≤ {args.tol:g} · max(1, |q̈|): {'OK' if worst <= args.tol else 'FAILED'}"
    )
    for label, check in (("random states", rand), ("the run", along)):
        if check.relative > args.tol:
            print(
                f"  worst of {label}: q = {np.round(check.q, 4).tolist()}, "
                f"q̇ = {np.round(check.qd, 4).tolist()}, u = {np.round(check.u, 3).tolist()}, "
                f"|q̈| = {check.qacc:.3g} rad/s², cond(M) = {check.cond:.3g}"
            )
            for reason in check.reasons:
                print(f"    because {reason}")
    gap_ok = not gap.relative > gap.tolerance
    tested = gap.relative == gap.relative  # NaN: RK4, no first-order step to compare
    print(
        f"integration rule along the run, |Δq̇/dt − q̈| ≤ {gap.tolerance:g} · max(1, |q̈|): "
        + (
            f"worst {gap.gap:.3g} rad/s² ({gap.relative:.3g}): "
            + ("OK" if gap_ok else f"FAILED — {gap.cause}")
            if tested
            else "not tested (RK4 averages four stages: no first-order step to compare)"
        )
    )
    return 0 if worst <= args.tol and gap_ok else TRUTH_INVALID


def _study(args: argparse.Namespace, compute, write, stem: str) -> int:
    """A study's command: the output folder made, the study run (``compute(execution)``),
    its markdown printed."""
    with _executing(args, args.out, (f"{stem}.md", f"{stem}.json", f"{stem}.csv")) as ex:
        text = write(compute(ex), args.out)
    if not args.quiet:
        print(text)
    print(f"wrote {args.out}/{stem}.md, {stem}.json, {stem}.csv")
    return 0


def study_command(cmd):
    """The command of a registered study (cli/studies.py): its study and writer imported when
    it runs, the study on the job machinery, its report written and printed."""

    def command(args: argparse.Namespace) -> int:
        run_it, write = (
            getattr(import_module(m), f) for m, f in (x.split(":") for x in (cmd.study, cmd.writer))
        )
        options = cmd.options(args)
        seeds = [0] if args.quick else args.seeds
        changes = _changes(args)
        if changes:
            if "changes" not in inspect.signature(run_it).parameters:
                raise ConfigError(f"{cmd.name} takes no --set or --duration")
            options["changes"] = changes
        return _study(
            args,
            lambda ex: run_it(seeds, ex, progress=_quiet(args), **options),
            write,
            cmd.stem,
        )

    return command


def cmd_adapt(args: argparse.Namespace) -> int:
    from lbcl_mj.api import adapt

    if args.out is None:
        args.out = Path(f"{Path(args.model).stem}_adapted.xml")
    from lbcl_mj.plant.mjcf import included_files

    inputs = included_files(Path(args.model))
    if Path(args.out).resolve() in inputs:
        what = "the model itself" if Path(args.out).resolve() == inputs[0] else "a file it includes"
        raise ConfigError(f"--out {args.out} is {what}: adapt never overwrites its input")
    check_output_file(args.out, "--out")
    if args.scenario is not None:
        check_output_file(args.scenario, "--scenario")
        if args.scenario.suffix != ".toml":  # before anything is written
            raise ConfigError(f"--scenario {args.scenario}: a scenario file ends in .toml")
    result = adapt(
        args.model,
        args.out,
        joints=args.joints,
        keep_mass=args.keep_mass,
        torque_limit=args.torque_limit,
        copy_assets=args.copy_assets,
    )
    for line in result.changes:
        print(f"  {line}")
    for line in result.warnings:
        print(f"lbcl-mj: warning: {line}", file=sys.stderr)
    if result.refused:  # written, so it can be looked at — but no run would take it
        print(
            f"lbcl-mj: error: wrote {args.out}, but a run would refuse it: {result.refused}",
            file=sys.stderr,
        )
        return 2
    if args.scenario is None:
        print(
            f"wrote {args.out} ({len(result.changes)} changes); check it: "
            f"lbcl-mj check-truth {args.out}"
        )
        return 0
    from lbcl_mj.studies.starter import starter

    print(f"wrote {args.out} ({len(result.changes)} changes); the starter scenario's physics:")
    made = starter(args.model, args.out, args.scenario, progress=lambda t: print(f"  {t}"))
    for t in made.tried[:-1]:
        print(f"  {t.words}: {'; '.join(t.problems)}")
    print(
        f"wrote {made.path} (physics: {made.chosen.words}, {made.chosen.integrator} at "
        f"{made.chosen.physics_dt:g} s); run it: lbcl-mj run {made.path}"
    )
    return 0


def cmd_tune(args: argparse.Namespace) -> int:
    from lbcl_mj.report.tuning import write_tuning
    from lbcl_mj.scenario import load_scenario
    from lbcl_mj.studies.tune import tune, write_tuned

    changes = _changes(args)
    sc = load_scenario(args.scenario, changes)
    if args.write and changes:
        raise ConfigError(
            "--write stores the tuning of the file as it is: drop --set/--duration, or copy "
            "the file and change it there"
        )
    out = Path(args.out or Path("out/tune") / sc.name)
    with _executing(args, out, ("tuning.md", "tuning.json", "tuning.csv")) as ex:
        _notes(sc, args)
        tuning = tune(args.scenario, args.laws, ex, _quiet(args), changes, not args.rescan)
    text = write_tuning(tuning, out, sc.name)
    if not args.quiet:
        print(text)
    chosen = ", ".join(f"{law} c = {tuning.scale[law]:g}" for law in tuning.laws)
    where = {"cache": "from the cache", "scenario": "from the file and the cache"}
    print(f"{sc.name}: {chosen} ({where.get(tuning.source, 'scanned')})")
    if args.write:
        write_tuned(Path(args.scenario), tuning)
        print(f"wrote [tuned] into {args.scenario}")
    print(f"wrote {out}/tuning.md, tuning.json, tuning.csv")
    return 0


def cmd_compile(args: argparse.Namespace) -> int:
    """Compile (or load from numba's cache) what every run runs compiled: ``make`` does it at
    install, so that the first ``make run`` starts at once. One compile serves every scenario,
    law and arm (the network's sizes are values, not types); the maxmin stack's refresh is
    compiled on its first use instead. The control step compiles here while a second process
    compiles the run's scoring, the oracle's solver and the comparator's recursion
    (independent units: on two cores the compile takes the step's time, not the sum; the
    scoring goes first there, so that this process finds it in the cache after the step)."""
    import subprocess

    from lbcl_mj import shipped
    from lbcl_mj.runs import warm_up
    from lbcl_mj.scenario import load_scenario

    t0 = time.perf_counter()
    others = subprocess.Popen(  # its announcement is this process's; its errors are shown
        [sys.executable, "-c", _OTHER_UNITS], stdout=subprocess.PIPE, stderr=subprocess.PIPE
    )
    try:
        warm_up(load_scenario(shipped.scenarios() / "arm" / "circular.toml"))
        out, err = others.communicate()
    finally:
        if others.poll() is None:
            others.kill()
    if others.returncode != 0:
        sys.stderr.write(err.decode(errors="replace"))
        print("lbcl-mj: error: compiling the oracle's solver failed", file=sys.stderr)
        return 1
    print(
        "lbcl-mj: the control step, the scoring, the oracle's solver and the comparator's "
        f"recursion are compiled and cached ({time.perf_counter() - t0:.1f} s; the scoring, "
        f"the solver and the recursion {float(out.split()[-1]):.1f} s of it, beside the step)"
    )
    return 0


_OTHER_UNITS = """
import time
from lbcl_mj import shipped
from lbcl_mj._jit import compiling
from lbcl_mj.identify import rls, trust_region
from lbcl_mj.scenario import load_scenario
from lbcl_mj.scoring.truth import prepare_scoring
from lbcl_mj.sim.setup import build
t0 = time.perf_counter()
with compiling():
    with build(load_scenario(shipped.scenarios() / "arm" / "circular.toml")) as setup:
        prepare_scoring(setup)  # first: the step's process loads it from the cache at its end
    trust_region.warm_up()
    rls.warm_up()
print(time.perf_counter() - t0)
"""


def cmd_scenarios(args: argparse.Namespace) -> int:
    """Every shipped scenario: the name to pass (``arm/circular``), its plant kind and law, and
    its description — read from the files (a file that does not load is listed with why)."""
    import tomllib

    root = shipped.scenarios()
    rows = []
    for name in shipped.scenario_names():
        path = root / f"{name}.toml"
        try:
            data = tomllib.loads(path.read_text(encoding="utf-8"))
            kind = data.get("plant", {}).get("kind", "paper")
            rows.append((name, kind, data.get("law", "alg1"), data.get("description", "")))
        except (OSError, tomllib.TOMLDecodeError) as exc:
            rows.append((name, "?", "?", f"does not read: {exc}"))
    width = max(len(r[0]) for r in rows)
    for name, kind, law, words in rows:
        print(f"{name:<{width}}  {kind:<5}  {law:<8}  {words}")
    if not args.quiet:
        where = shipped.display(root)
        print(f"{len(rows)} scenarios in {where}; run one: lbcl-mj run {rows[0][0]}")
    return 0


def cmd_show(args: argparse.Namespace) -> int:
    """The scenario resolved, as TOML (scenario/show.py), on stdout."""
    from lbcl_mj.scenario import load_scenario
    from lbcl_mj.scenario.show import resolved_toml

    sys.stdout.write(resolved_toml(load_scenario(args.scenario, _changes(args))))
    return 0


COMMANDS = {
    "run": cmd_run,
    "reproduce": cmd_reproduce,
    "compare": cmd_compare,
    "check-truth": cmd_check_truth,
    "regress": cmd_regress,
    "sweep": cmd_sweep,
    "adapt": cmd_adapt,
    "tune": cmd_tune,
    "compile": cmd_compile,
    "scenarios": cmd_scenarios,
    "show": cmd_show,
}


def command_of(name: str):
    """The function of command ``name``: a built-in one, or a registered study's — read from
    the registry when it runs, so a study registered after this module loads has its command."""
    return COMMANDS[name] if name in COMMANDS else study_command(STUDIES[name])

"""The command line's arguments: one parser, and a type for everything a user can type.

Every bad argument is refused by argparse before anything runs, in one line naming the
argument and the expected form (exit 2): files named as the README names them
(``scenarios/…``, ``models/…``) are found from any folder (lbcl_mj/shipped.py); seeds are
non-negative integers (at most
:data:`MAX_SEEDS` in one command), counts positive integers, tolerances and boxes positive
finite numbers, laws one of the three.
"""

from __future__ import annotations

import argparse
import math
import re
import tomllib
from pathlib import Path

from lbcl_mj import shipped
from lbcl_mj.cli.studies import STUDIES
from lbcl_mj.laws import law_names
from lbcl_mj.version import __version__

MAX_SEEDS = 100_000  # seeds in one command
SEEDS_HELP = "K (seeds 0..K-1) or A:B (seeds A..B-1)"
DEFAULT_ARM = shipped.models() / "scene_arm2dof.xml"


class Parser(argparse.ArgumentParser):
    """An argparse parser whose errors are one line (no usage block) and exit 2."""

    def error(self, message: str):
        self.exit(2, f"lbcl-mj: error: {message} (see `{self.prog} --help`)\n")


def _integer_from(text: str, least: int) -> int:
    """An integer ≥ ``least``; an ArgumentTypeError saying so otherwise."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected an integer ≥ {least}, got {text!r}") from None
    if value < least:
        raise argparse.ArgumentTypeError(f"expected an integer ≥ {least}, got {value}")
    return value


def seed(text: str) -> int:
    """A seed: an integer ≥ 0."""
    return _integer_from(text, 0)


def seed_list(text: str) -> list[int]:
    """``K`` → seeds 0..K-1; ``A:B`` → A..B-1 (0 ≤ A < B, at most MAX_SEEDS seeds)."""
    try:
        a, b = (seed(p) for p in text.split(":")) if ":" in text else (0, seed(text))
    except (ValueError, argparse.ArgumentTypeError):
        raise argparse.ArgumentTypeError(
            f"expected K or A:B (integers ≥ 0), got {text!r}"
        ) from None
    if not a < b:
        raise argparse.ArgumentTypeError(f"no seeds in {text!r} (expected K ≥ 1 or A < B)")
    if b - a > MAX_SEEDS:
        raise argparse.ArgumentTypeError(f"{b - a} seeds in {text!r}; at most {MAX_SEEDS}")
    return list(range(a, b))


def positive_int(text: str) -> int:
    return _integer_from(text, 1)


def positive_float(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number > 0, got {text!r}") from None
    if not (math.isfinite(value) and value > 0):
        raise argparse.ArgumentTypeError(f"expected a finite number > 0, got {text!r}")
    return value


def setting(text: str) -> tuple[str, object]:
    """``KEY=VALUE``: a dotted scenario key and a TOML value (a bare word is a string), set as
    if the file said it (validated when the scenario loads)."""
    key, sep, value = text.partition("=")
    if not sep or not key.strip() or not value.strip():
        raise argparse.ArgumentTypeError(
            f"expected KEY=VALUE with a dotted scenario key, e.g. sim.duration=20, got {text!r}"
        )
    if not re.fullmatch(r"[A-Za-z_]\w*(\.[A-Za-z_]\w*)*", key.strip()):
        raise argparse.ArgumentTypeError(
            f"{text!r}: the key {key.strip()!r} is not a dotted scenario key (names joined by "
            "dots, e.g. sim.duration or gains.gamma1)"
        )
    try:
        parsed = tomllib.loads(f"v = {value.strip()}")["v"]
    except tomllib.TOMLDecodeError:
        parsed = value.strip()  # a bare word: law=alg2, stack.policy=maxmin
    return key.strip(), parsed


def _executors(p: argparse.ArgumentParser, resumes: bool = True) -> None:
    """--workers and --dask: on every command that runs many jobs (studies/jobs.Execution)."""
    p.add_argument(
        "--workers",
        type=positive_int,
        default=None,
        help="processes, or local Dask workers (default: CPU count)",
    )
    kept = " Finished runs are kept in OUT/jobs: rerunning the command resumes." * resumes
    p.add_argument(
        "--dask",
        metavar="ADDRESS",
        help="run the jobs on Dask: 'local' (a LocalCluster of --workers processes) or a "
        "scheduler address such as tcp://HOST:8786 (its workers need lbcl-mj and the same "
        "files at the same paths)." + kept,
    )


def _scenario_options(p: argparse.ArgumentParser) -> None:
    """--set and --duration: on every command that takes a scenario."""
    p.add_argument(
        "--set",
        dest="changes",
        metavar="KEY=VALUE",
        type=setting,
        action="append",
        default=[],
        help="set a scenario key as if the file said it (dotted, repeatable), e.g. "
        "--set gains.gamma1=0.2 --set stack.policy=maxmin",
    )
    p.add_argument(
        "--duration",
        dest="changes",
        metavar="T",
        type=lambda text: ("sim.duration", positive_float(text)),
        action="append",
        default=argparse.SUPPRESS,
        help="sim.duration [s] (the same as --set sim.duration=T: of the two, the later wins)",
    )


def law_list(text: str) -> list[str]:
    laws = [x for x in text.split(",") if x]
    unknown = sorted(set(laws) - set(law_names()))
    if unknown or not laws:
        raise argparse.ArgumentTypeError(
            f"unknown law(s) {unknown or [text]}; expected some of {sorted(law_names())}, "
            "comma-separated"
        )
    return laws


SCENARIO_HELP = "a scenario .toml, or a shipped one by name (e.g. arm/circular)"


def _run(sub) -> None:
    r = sub.add_parser("run", help="run one scenario with one law")
    r.add_argument("scenario", type=shipped.scenario_path, help=SCENARIO_HELP)
    r.add_argument("--law", choices=sorted(law_names()), help="override the scenario's law")
    r.add_argument("--seed", type=seed, help="seed of θ̂(0) ~ U (default: the scenario's)")
    r.add_argument("--theta0", type=Path, help="θ̂(0) from a .npy of length ρ (overrides --seed)")
    r.add_argument("--out", type=Path, help="output folder (default: out/runs/NAME_LAW_sSEED)")
    r.add_argument("--rrd", type=Path, help="also write a Rerun recording to this .rrd file")
    r.add_argument(
        "--allow-integration-gap",
        action="store_true",
        help="exit 0 even when the physics step departs from q̈ by more than "
        "metrics.integration_tolerance (the flag is still printed and recorded)",
    )
    _scenario_options(r)


def experiment_folder(text: str) -> Path:
    """A folder of the paper's four experiments ({f1,f2}_{circular,sinusoid}.toml): a shipped
    set's name (``paper``, ``paper_as_run``) or a path."""
    folder = Path(text) if Path(text).is_dir() else shipped.scenarios() / text
    missing = [
        f"{d}_{t}.toml"
        for d in ("f1", "f2")
        for t in ("circular", "sinusoid")
        if not (folder / f"{d}_{t}.toml").is_file()
    ]
    if missing:
        raise argparse.ArgumentTypeError(
            f"{text!r} is not a folder of the four experiments (expected 'paper', "
            f"'paper_as_run' or a folder holding {', '.join(missing)})"
        )
    return folder


def _studies(sub) -> None:
    for name, helptext, out in (
        ("reproduce", "regenerate the paper's Tables I and II and Figs 1–4", Path("out/paper")),
        ("compare", "every law on one scenario, as published and tuned, as a report", None),
    ):
        p = sub.add_parser(name, help=helptext)
        if name == "compare":
            p.add_argument("scenario", type=shipped.scenario_path, help=SCENARIO_HELP)
            p.add_argument("--no-rrd", action="store_true", help="skip the Rerun recording")
            p.add_argument(
                "--dither-off",
                action="store_true",
                help="also run every comparator with the dither off (γ3 = 0): whether the "
                "paper's dither helps a linear model (excitation-study has it at 20 seeds)",
            )
            p.add_argument(
                "--record",
                action="store_true",
                help="keep this comparison (≥ 5 seeds) as the scenario's record, "
                "NAME.record.json beside its file: a one-seed compare shows its intervals",
            )
            p.add_argument(
                "--laws",
                type=law_list,
                help="only these laws, comma-separated (the baseline is always added: every "
                "improvement is against it; default: every law the plant allows)",
            )
            _scenario_options(p)
        else:
            p.add_argument(
                "--scenarios",
                type=experiment_folder,
                default="paper",
                help="'paper' (as printed, default), 'paper_as_run' (as the "
                "authors' code runs it) or a folder",
            )
            _scenario_options(p)  # then not the paper's settings: no printed values shown
        p.add_argument("--seeds", type=seed_list, default="1", help=SEEDS_HELP)
        where = " (default: out/compare/NAME)" if out is None else ""
        p.add_argument("--out", type=Path, default=out, help="output folder" + where)
        _executors(p)
    w = sub.add_parser("sweep", help="every scenario × law × seed; resumable; aggregated")
    w.add_argument(
        "scenarios", type=shipped.scenario_path, nargs="+", help="scenario files or names"
    )
    w.add_argument(
        "--laws", type=law_list, default=sorted(law_names()), help="comma-separated laws"
    )
    w.add_argument("--seeds", type=seed_list, default="1", help=SEEDS_HELP)
    _executors(w, resumes=False)
    w.add_argument(
        "--out", type=Path, default=Path("out/sweep"), help="output folder (one file per run)"
    )
    _scenario_options(w)
    g = sub.add_parser("regress", help="the regression setting of Sec. II: NLR laws, gradient")
    g.add_argument("scenario", type=shipped.scenario_path, help=SCENARIO_HELP)
    g.add_argument("--seeds", type=seed_list, default="1", help=SEEDS_HELP)
    g.add_argument("--out", type=Path, default=Path("out/regression"), help="output folder")
    _scenario_options(g)


def _check_truth(sub) -> None:
    t = sub.add_parser("check-truth", help="Pinocchio's f + u against MuJoCo's q̈ on a model")
    t.add_argument(
        "model",
        type=shipped.locate,
        nargs="?",
        default=None,
        help="an MJCF model (default: the scenario's with --scenario, else the shipped 2-DOF "
        "arm, models/scene_arm2dof.xml)",
    )
    t.add_argument(
        "--scenario",
        type=shipped.locate,
        help="check along this scenario's own run — its model, integrator, steps, reference "
        "— instead of the check's own reference at the model's physics",
    )
    t.add_argument(
        "--tol", type=positive_float, default=1e-9, help="largest accepted residual [rad/s²]"
    )
    t.add_argument("--states", type=positive_int, default=200, help="random states to check")
    t.add_argument(
        "--qd-max",
        type=positive_float,
        default=3.0,
        help="velocity box |q̇| ≤ QD_MAX of the random states [rad/s, m/s]",
    )
    t.add_argument("--u-max", type=positive_float, default=20.0, help="random |u| ≤ U_MAX [rad/s²]")
    t.add_argument(
        "--duration", type=positive_float, default=10.0, help="length of the run checked [s]"
    )


def _study(sub, name: str, help: str, seeds: str, out: str, description: str | None = None):
    """A study's parser: --seeds (default ``seeds``), --out (default out/``out``), --workers."""
    a = sub.add_parser(name, help=help, description=description)
    a.add_argument("--seeds", type=seed_list, default=seeds, help=SEEDS_HELP)
    a.add_argument("--out", type=Path, default=Path("out") / out, help="output folder")
    _executors(a)
    return a


def study_time(seed_s: float | None, seeds: str) -> str:
    """What a study costs on a 2-core machine, in words, from one seed's measured time."""
    if seed_s is None:
        return ""
    k = len(seed_list(seeds))

    def words(t: float) -> str:
        return f"{t:.0f} s" if t < 120 else f"{t / 60:.0f} min"

    return (
        f" Time on a quiet 2-core machine: ≈ {words(seed_s * k)} at the default {k} seeds "
        f"(≈ {words(seed_s)} a seed; docs/speed.md); --quick runs one seed."
    )


def _registered_studies(sub) -> None:
    """Every registered study command (cli/studies.py), its parser from its record; its
    --help states its time, and --quick runs it at one seed."""
    for cmd in STUDIES.values():
        about = (cmd.description or cmd.help).rstrip(".") + "." + study_time(cmd.seed_s, cmd.seeds)
        p = _study(sub, cmd.name, cmd.help, cmd.seeds, cmd.stem, about)
        p.add_argument(
            "--quick",
            action="store_true",
            help="one seed (seed 0) instead of --seeds: the study's shape in a fraction of its "
            "time, not its intervals",
        )
        _scenario_options(p)  # every run of the study, before its own variants
        cmd.arguments(p)


def _adapt(sub) -> None:
    a = sub.add_parser(
        "adapt",
        help="a scoreable arm from a published MJCF: servos → motors, gripper and props off",
        description="Write a model lbcl-mj can score from a published arm (MuJoCo Menagerie "
        "and the like), printing every change: servos → <motor> with the file's torque limits, "
        "gripper subtrees, props, tendons, equality constraints, sensors and keyframes "
        "removed, contacts disabled, frictionloss → the Coulomb numerics, meshes by reference.",
    )
    a.add_argument("model", type=shipped.locate, help="the published MJCF")
    a.add_argument(
        "-o",
        "--out",
        type=Path,
        help="the adapted MJCF to write (default: MODEL's name + _adapted.xml, in this folder)",
    )
    a.add_argument(
        "--joints",
        type=lambda t: [x for x in t.split(",") if x],
        help="the chain's joints, comma-separated (default: every joint with an actuator of "
        "its own, not coupled by a tendon or an equality constraint)",
    )
    a.add_argument(
        "--keep-mass",
        action="store_true",
        help="weld the removed subtrees (their joints deleted, their mass kept) instead",
    )
    a.add_argument(
        "--torque-limit",
        type=positive_float,
        help="|τ| limit [N m] for motors whose file states none",
    )
    a.add_argument(
        "--copy-assets",
        action="store_true",
        help="copy the model's mesh and texture files into assets/ beside the output (default: "
        "refer to the original's, by a path relative to the output's folder)",
    )
    a.add_argument(
        "--scenario",
        type=Path,
        help="also write a starter scenario (.toml) for the adapted arm: a sine per joint "
        "around the home pose, Ω, the scaled problem, and a physics tried by a probe "
        "(lbcl_mj/studies/starter.py)",
    )


def _tune(sub) -> None:
    t = sub.add_parser(
        "tune",
        help="the tuning protocol: each law's Γ(0) scale by one scan on seeds 1000–1002",
        description="Every law's adaptation gain Γ(0) = c·gains.Gamma0 chosen by the same scan "
        "(c = 0.1 … 316, half-decade steps) on the tuning seeds 1000–1002, minimising the "
        "end-of-run near-data error relative to f̂ ≡ 0 (studies/tune.py). Cached per "
        "scenario; --write stores it in the scenario file's [tuned] section. Time on a quiet "
        "2-core machine: ≈ 75 s for the arm's circle, its five laws (120 runs of 100 s; "
        'docs/speed.md, "Studies").',
    )
    t.add_argument("scenario", type=shipped.scenario_path, help=SCENARIO_HELP)
    t.add_argument(
        "--laws", type=law_list, default=None, help="comma-separated laws (default: every one)"
    )
    t.add_argument("--out", type=Path, help="output folder (default: out/tune/NAME)")
    t.add_argument(
        "--write", action="store_true", help="store the result in the scenario file's [tuned]"
    )
    t.add_argument("--rescan", action="store_true", help="scan again even when cached")
    _executors(t)
    _scenario_options(t)


def _compile(sub) -> None:
    sub.add_parser("compile", help="compile the control step now (the first run would; once)")


def _scenarios(sub) -> None:
    sub.add_parser(
        "scenarios",
        help="list the shipped scenarios: the name to pass, its plant, law and description",
    )


def _show(sub) -> None:
    p = sub.add_parser(
        "show",
        help="print a scenario resolved — every value, defaults included — as TOML that "
        "loads back as the same scenario",
    )
    p.add_argument("scenario", help="a scenario .toml, or a shipped one by name (arm/circular)")
    _scenario_options(p)


class DefaultsFormatter(argparse.HelpFormatter):
    """Help with every option's default said (unless its text says it, or it has none)."""

    def _get_help_string(self, action: argparse.Action) -> str:
        text = action.help or ""
        default = action.default
        if "default" in text or default in (None, False, [], argparse.SUPPRESS):
            return text
        shown = default.as_posix() if isinstance(default, Path) else default
        return f"{text} (default: {shown})"


EXAMPLES = {
    "run": "lbcl-mj run arm/circular --law alg2 --seed 3 --set sim.duration=20",
    "compare": "lbcl-mj compare scenarios/paper/f1_circular.toml --seeds 10 -q",
    "reproduce": "lbcl-mj reproduce --seeds 10 --scenarios paper_as_run",
    "sweep": "lbcl-mj sweep paper/f1_circular arm/circular --seeds 0:100 --out out/sweep",
    "regress": "lbcl-mj regress regression/f1_multisine --seeds 2",
    "check-truth": "lbcl-mj check-truth models/scene_puma3dof.xml --states 500",
    "adapt": "lbcl-mj adapt panda.xml -o panda_scoreable.xml --scenario panda.toml",
    "compile": "lbcl-mj compile",
    "scenarios": "lbcl-mj scenarios",
    "show": "lbcl-mj show arm/circular --set stack.policy=maxmin",
    "tune": "lbcl-mj tune arm/circular",
    **{name: cmd.example for name, cmd in STUDIES.items() if cmd.example},
}


def _habits(sub) -> None:
    """Every command: its defaults in --help, an example, -q and -v."""
    for name, p in sub.choices.items():
        p.formatter_class = DefaultsFormatter
        p.epilog = f"example: {EXAMPLES[name]}" if name in EXAMPLES else None
        loud = p.add_mutually_exclusive_group()
        loud.add_argument(
            "-q", "--quiet", action="store_true", help="only the result lines and errors"
        )
        loud.add_argument(
            "-v", "--verbose", action="store_true", help="also the scenario's notes and timings"
        )


def parser() -> Parser:
    p = Parser(
        prog="lbcl-mj",
        description="Lyapunov-based concurrent-learning DNN control in "
        "MuJoCo: run, compare, reproduce, sweep, regress, "
        f"check-truth, {', '.join(STUDIES)}, adapt, tune, compile, scenarios",
        epilog="`lbcl-mj COMMAND --help` for a command's options, defaults and an example; "
        "`python -m lbcl_mj` is the same command",
    )
    p.add_argument("--version", action="version", version=f"lbcl-mj {__version__}")
    sub = p.add_subparsers(dest="command", required=True)
    _run(sub)
    _studies(sub)
    _check_truth(sub)
    _registered_studies(sub)
    _adapt(sub)
    _tune(sub)
    _compile(sub)
    _scenarios(sub)
    _show(sub)
    _habits(sub)
    return p

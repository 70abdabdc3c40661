"""The study commands, registered as laws and plant kinds are: one :class:`StudyCommand` record
each, :func:`register_study` — its parser (``--seeds``, ``--out``, ``--workers``, ``--dask``,
and its own options) and its command (the study run on the job machinery, its report written
and printed) come from the record, so a new study edits nothing else of the CLI.

The study and its writer are named as ``"module:function"`` and imported when the command
runs (``lbcl-mj --help`` stays light): the study is called as
``study(seeds, execution, progress=…, **options(args))``, the writer as
``writer(result, out)`` → the markdown it wrote to ``out/<stem>.md``.
"""

from __future__ import annotations

import argparse
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any


@dataclass(frozen=True, kw_only=True)
class StudyCommand:
    name: str  # the command, e.g. "margin-study"
    help: str  # one line for `lbcl-mj --help`
    study: str  # "module:function" that runs it
    writer: str  # "module:function" that writes its report
    stem: str  # its files: <stem>.md, .json, .csv (and its default folder out/<stem>)
    seeds: str = "10"  # --seeds' default
    description: str | None = None  # the command's --help text
    example: str | None = None  # an example command line (--help's epilog)
    # [s] one seed's time on a quiet 2-core machine (`make bench-studies`: docs/speed.md's
    # "Studies" table, measured; --help shows it and its scaling to the default seeds)
    seed_s: float | None = None
    arguments: Callable[[argparse.ArgumentParser], None] = field(default=lambda p: None)
    options: Callable[[argparse.Namespace], dict[str, Any]] = field(default=lambda a: {})


STUDIES: dict[str, StudyCommand] = {}


def register_study(command: StudyCommand) -> StudyCommand:
    """Add a study command (its name must be new)."""
    if command.name in STUDIES:
        raise ValueError(f"study command {command.name!r} is registered already")
    STUDIES[command.name] = command
    return command


def _no_scan(p: argparse.ArgumentParser) -> None:
    p.add_argument("--no-scan", action="store_true", help="the ablation only, no γ3 scan")


register_study(
    StudyCommand(
        name="ablation",
        seed_s=58.2,
        help="paper as printed → as run, one change at a time; γ3 scan",
        study="lbcl_mj.studies.ablation:ablation",
        writer="lbcl_mj.report.ablation:write_ablation",
        stem="ablation",
        example="lbcl-mj ablation --seeds 10 --no-scan",
        arguments=_no_scan,
        options=lambda a: {"scan": not a.no_scan},
    )
)
register_study(
    StudyCommand(
        name="stack-study",
        seed_s=63.1,
        help="stack policies × laws on every paper and arm scenario",
        study="lbcl_mj.studies.stack_study:stack_study",
        writer="lbcl_mj.report.stack_study:write_stack_study",
        stem="stack_study",
        example="lbcl-mj stack-study --seeds 10",
    )
)
register_study(
    StudyCommand(
        name="excitation-study",
        seed_s=87.8,
        help="graded references × the laws: where f is learned, by coverage of Ω",
        study="lbcl_mj.studies.excitation:excitation_study",
        writer="lbcl_mj.report.excitation:write_excitation",
        stem="excitation",
        seeds="20",
        description="The graded-excitation references of scenarios/excitation/ on the paper's "
        "plant and the arm: coverage of Ω, the stack's excitation, FE, errors by distance from "
        "the data, improvements with intervals.",
        example="lbcl-mj excitation-study --seeds 20",
    )
)
register_study(
    StudyCommand(
        name="robustness-study",
        seed_s=34.9,
        help="sensing, drive and payload imperfections × the laws: how each degrades",
        study="lbcl_mj.studies.robustness:robustness_study",
        writer="lbcl_mj.report.robustness:write_robustness",
        stem="robustness",
        description="The arm on the circular reference under encoder quantization, velocity "
        "by differences (with and without a 30 Hz low-pass), position noise, sensing and drive "
        "delays, torque noise and a payload change at t = 50 s, each at two levels, for "
        "Algorithm 1 (window and maxmin stacks), Algorithm 2, the baseline and the rigid-body "
        "RLS comparator: errors, band errors, diverged runs, limit cycles, FE, recovery, "
        "paired improvements.",
        example="lbcl-mj robustness-study --seeds 10",
    )
)
register_study(
    StudyCommand(
        name="margin-study",
        seed_s=28.3,
        help="k1 × sensing delay: the loop's phase margin and spectral radius beside each "
        "law's run",
        study="lbcl_mj.studies.margin:margin_study",
        writer="lbcl_mj.report.margin:write_margin",
        stem="margin",
        seeds="3",
        description="The arm's circle for Algorithm 1, the baseline and the RBF comparator at "
        "k1 = 10, 20, 30, 40, 60 and a sensing delay of 0–3 control steps, beside the "
        "PD/filtered-error loop's analytic phase margin and the exact discrete loop's "
        "spectral radius: where delay breaks the loop (limit cycles, saturation), not "
        "learning. 180 runs of 100 s at 3 seeds.",
        example="lbcl-mj margin-study --seeds 3",
    )
)

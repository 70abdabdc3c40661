"""Benchmark: every study's run count at its default seeds, and its time on this machine.

Counts come from the studies' own plans (no run). Times: each study as a fresh ``lbcl-mj``
process at ``--seeds S`` (default 1) into a fresh folder (nothing to resume), with the user's
caches as they are — the tuning and θ* cached after a study's first use (``--warm``: one
untimed call of each study first, to make sure); the time at the default seeds is that
time × (default seeds / S) — the runs of one seed are the same work for every seed, so the
scaling is linear but for the fixed parts (process start, oracle fits, the report), which it
overstates. ``--full`` times the studies
at their default seeds instead (hours: the excitation study alone is ≈ an hour). Prints a
markdown table. No test asserts a time.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from lbcl_mj import shipped
from lbcl_mj.scenario import load_scenario
from lbcl_mj.sim import applicable_laws
from lbcl_mj.studies import ablation, excitation, margin, reproduce, robustness, stack_study
from lbcl_mj.studies.compare import Plan
from lbcl_mj.studies.tune import known
from lbcl_mj.studies.tune import plan as tune_plan

LBCL = Path(sys.executable).with_name("lbcl-mj")
MAIN = shipped.scenarios() / "arm" / "circular.toml"


def counts() -> dict[str, tuple[int, str, int]]:
    """Study → (its default seeds, its command's arguments, runs at the default seeds)."""
    sc = load_scenario(MAIN)
    laws = tuple(applicable_laws(sc))
    main = Plan(str(MAIN), sc, [0], laws, known(sc))
    excite = excitation.study_scenarios()
    tunings = {str(p): known(load_scenario(p)) for p in excite}
    return {
        "compare arm/circular": (1, "compare arm/circular", len(main.first())),
        "tune arm/circular --rescan": (
            0,
            "tune arm/circular --rescan",
            len(tune_plan(str(MAIN), sc, laws)),
        ),
        "reproduce": (1, "reproduce", len(reproduce.paper_jobs(reproduce.PAPER_SCENARIOS, [0]))),
        "ablation": (10, "ablation", len(ablation.plan(list(range(10)), True)[0])),
        "stack-study": (
            10,
            "stack-study",
            len(stack_study.plan(stack_study.study_scenarios(), list(range(10)))),
        ),
        "excitation-study": (
            20,
            "excitation-study",
            len(excitation.plan(excite, list(range(20)), tunings)[0]),
        ),
        "robustness-study": (
            10,
            "robustness-study",
            len(robustness.plan(robustness.study_scenario(), list(range(10)))[0]),
        ),
        "margin-study": (3, "margin-study", len(margin.plan(margin.SCENARIO, list(range(3))))),
    }


def timed(args: list[str], env: dict[str, str], out: Path) -> float:
    t0 = time.perf_counter()
    subprocess.run(
        [str(LBCL), *args, "--out", str(out), "-q"],
        env=env,
        check=True,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    return time.perf_counter() - t0


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--seeds", type=int, default=1, help="seeds each study is timed at")
    p.add_argument("--full", action="store_true", help="time at the default seeds")
    p.add_argument("--only", help="comma-separated studies (default: all)")
    p.add_argument("--warm", action="store_true", help="one untimed call of each study first")
    opts = p.parse_args()
    table = counts()
    chosen = opts.only.split(",") if opts.only else list(table)
    print("| study | default seeds | runs | timed at | time | at the default seeds |")
    print("|---|---|---|---|---|---|")
    with tempfile.TemporaryDirectory(prefix="lbcl_bench_") as tmp:
        env = dict(os.environ)
        for name in chosen:
            seeds, command, runs = table[name]
            args = command.split()
            at = seeds if opts.full or seeds == 0 else min(opts.seeds, seeds)
            extra = ["--seeds", str(at)] if seeds else []
            if opts.warm:  # the tuning, θ* and the compile cached
                timed([*args, *extra], env, Path(tmp) / "warm")
            seconds = timed([*args, *extra], env, Path(tmp) / name.replace(" ", "_"))
            scaled = seconds * seeds / at if seeds else seconds
            print(
                f"| `lbcl-mj {command}` | {seeds or '–'} | {runs} | {at or '–'} seed(s) | "
                f"{seconds:.1f} s | {_hms(scaled)}{'' if at == seeds or not seeds else ' (×)'} |",
                flush=True,
            )


def _hms(seconds: float) -> str:
    return f"{seconds:.0f} s" if seconds < 90 else f"{seconds / 60:.1f} min"


if __name__ == "__main__":
    main()

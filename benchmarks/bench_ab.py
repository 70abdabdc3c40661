"""A/B benchmark: this checkout against another one (``--other PATH``), in one call.

Each round runs, in fresh processes and alternately (A B A B …, so that a machine's drift
reaches both alike), one 100 s run of the paper's f1 circular scenario and of the arm's
circular scenario per law through each checkout's own ``lbcl_mj`` (``PYTHONPATH``), after a
warm-up run that compiles or loads the step, and the median control step at a full stack of
N = 200 for the networks [10, 10] (ρ = 182) and [20, 20] (ρ = 562), by each checkout's own
``bench_scaling.per_step``. Prints the median of each over the rounds, and B / A. No test
asserts a time. ``make bench-ab OTHER=PATH``.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
CASES = (
    ("scenarios/paper/f1_circular.toml", "alg1"),
    ("scenarios/paper/f1_circular.toml", "baseline"),
    ("scenarios/arm/circular.toml", "alg1"),
)
SNIPPET = """
import json, sys
from lbcl_mj.runs import run
from lbcl_mj.scenario import load_scenario
sc = load_scenario(sys.argv[1])
run(sc, sys.argv[2], 0)  # compile or load, then the timed run
print(json.dumps(run(sc, sys.argv[2], 0)[0].metrics["wall_s"]))
"""


STEPS = ((200, (10, 10)), (200, (20, 20)))  # (N, widths): issue 24's two step cases
STEP_SNIPPET = """
import json, sys
sys.path.insert(0, "benchmarks")
from bench_scaling import OFF, per_step
from lbcl_mj.scenario.budget import network_size
n, widths = int(sys.argv[1]), [int(w) for w in sys.argv[2].split(",")]
rho = network_size(2, widths)[0]
per_step(n, rho, widths, OFF)  # compile or load
print(json.dumps(per_step(n, rho, widths, OFF)))
"""


def loop_time(checkout: Path, scenario: str, law: str) -> float:
    """Seconds of one 100 s run's loop through ``checkout``'s code."""
    return _measure(checkout, [SNIPPET, str(checkout / scenario), law])


def step_time(checkout: Path, n: int, widths: tuple[int, ...]) -> float:
    """Seconds per control step at a full stack of ``n`` through ``checkout``'s code."""
    return _measure(checkout, [STEP_SNIPPET, str(n), ",".join(map(str, widths))])


def _measure(checkout: Path, args: list[str]) -> float:
    env = dict(os.environ, PYTHONPATH=str(checkout))
    out = subprocess.run(
        [sys.executable, "-c", *args],
        env=env,
        cwd=checkout,
        check=True,
        capture_output=True,
        text=True,
    )
    return float(json.loads(out.stdout.strip().splitlines()[-1]))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--other", type=Path, required=True, help="the other checkout (A)")
    ap.add_argument("--rounds", type=int, default=5)
    args = ap.parse_args()
    a, b = args.other.resolve(), ROOT
    times = {(who, case): [] for who in "AB" for case in (*CASES, *STEPS)}
    for _ in range(args.rounds):
        for case in CASES:
            for who, checkout in (("A", a), ("B", b)):
                times[who, case].append(loop_time(checkout, *case))
        for case in STEPS:
            for who, checkout in (("A", a), ("B", b)):
                times[who, case].append(step_time(checkout, *case))
    print(f"A = {a}\nB = {b} (this checkout); medians of {args.rounds} rounds")
    print(f"{'case':<38} {'A':>9} {'B':>9} {'B / A':>7}")
    for case in (*CASES, *STEPS):
        ta, tb = (statistics.median(times[w, case]) for w in "AB")
        if case in STEPS:
            label, unit = f"step, N = {case[0]}, widths {list(case[1])}", 1e3
        else:
            label, unit = f"{Path(case[0]).stem} ({Path(case[0]).parent.name}), {case[1]}", 1.0
        suffix = "ms" if unit == 1e3 else "s"
        print(
            f"{label:<38} {unit * ta:>7.3f}{suffix:>2} {unit * tb:>7.3f}{suffix:>2} {tb / ta:>7.3f}"
        )


if __name__ == "__main__":
    main()

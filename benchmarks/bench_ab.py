"""A/B benchmark: this checkout against another one (``--other PATH``), in one call.

Each round runs, in fresh processes and alternately (A B A B …, so that a machine's drift
reaches both alike), one 100 s run of the paper's f1 circular scenario and of the arm's
circular scenario per law through each checkout's own ``lbcl_mj`` (``PYTHONPATH``), after a
warm-up run that compiles or loads the step. Prints the median loop time (``wall_s``) of each,
and B / A. No test asserts a time. ``make bench-ab OTHER=PATH``.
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


def loop_time(checkout: Path, scenario: str, law: str) -> float:
    env = dict(os.environ, PYTHONPATH=str(checkout))
    out = subprocess.run(
        [sys.executable, "-c", SNIPPET, str(checkout / scenario), law],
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
    times = {(who, case): [] for who in "AB" for case in CASES}
    for _ in range(args.rounds):
        for case in CASES:
            for who, checkout in (("A", a), ("B", b)):
                times[who, case].append(loop_time(checkout, *case))
    print(f"A = {a}\nB = {b} (this checkout); median loop time of {args.rounds} rounds")
    print(f"{'scenario':<28} {'law':<9} {'A [s]':>8} {'B [s]':>8} {'B / A':>7}")
    for case in CASES:
        ta, tb = (statistics.median(times[w, case]) for w in "AB")
        print(f"{case[0]:<28} {case[1]:<9} {ta:>8.3f} {tb:>8.3f} {tb / ta:>7.3f}")


if __name__ == "__main__":
    main()

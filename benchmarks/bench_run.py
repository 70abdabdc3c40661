"""Benchmark: one paper run (f1 circular, 100 s = 10 k control steps, 100 k physics steps).

Prints a table of wall time per run and per control step, and the real-time factor, for each
law. No recording. Run with ``make bench`` (or ``python benchmarks/bench_run.py --repeat 3``).
Timing is measured here only; no test asserts a time.
"""

from __future__ import annotations

import argparse
import statistics
import time
from pathlib import Path

from lbcl_mj.runs import run
from lbcl_mj.scenario import load_scenario

SCENARIO = Path(__file__).resolve().parents[1] / "scenarios" / "paper" / "f1_circular.toml"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--laws", default="alg1,alg2,baseline")
    args = ap.parse_args()
    sc = load_scenario(SCENARIO)
    rows = []
    for law in args.laws.split(","):
        walls = []
        for _ in range(args.repeat):
            t0 = time.perf_counter()
            result, _ = run(sc, law, 0)
            walls.append(time.perf_counter() - t0)
        loop = result.metrics["wall_s"]
        steps = result.metrics["steps"]
        rows.append(
            (
                law,
                min(walls),
                statistics.median(walls),
                loop,
                1e6 * loop / steps,
                sc.sim.duration / loop,
            )
        )
    print(
        f"one paper run: {SCENARIO.name}, {sc.sim.duration:g} s simulated, "
        f"{round(sc.sim.duration / sc.sim.control_dt)} control steps, repeat {args.repeat}"
    )
    head = ("law", "min [s]", "median [s]", "loop [s]", "µs/step", "× real time")
    print(f"{head[0]:<9} " + " ".join(f"{h:>11}" for h in head[1:]))
    for law, mn, med, loop, us, rt in rows:
        print(f"{law:<9} {mn:11.3f} {med:11.3f} {loop:11.3f} {us:11.1f} {rt:11.1f}")


if __name__ == "__main__":
    main()

"""Benchmark: one paper run (f1 circular, 100 s = 10 k control steps, 100 k physics steps) on
the compiled and the Python loop, the arm run of `make run` (Python loop: its truth is
Pinocchio), and what a Rerun recording adds.

Prints a table of wall time per run and per control step, and the real-time factor, for each
law, then the recording overhead (``send_columns`` of every signal of the run into an .rrd).
Run with ``make bench`` (or ``python benchmarks/bench_run.py --repeat 3``). Timing is
measured here only; no test asserts a time.
"""

from __future__ import annotations

import argparse
import dataclasses
import statistics
import tempfile
import time
from pathlib import Path

from lbcl_mj.plant import load_model
from lbcl_mj.report.recording import write_recording
from lbcl_mj.runs import run
from lbcl_mj.scenario import load_scenario

ROOT = Path(__file__).resolve().parents[1]
SCENARIOS = (
    ROOT / "scenarios" / "paper" / "f1_circular.toml",
    ROOT / "scenarios" / "arm" / "circular.toml",
)


def time_runs(path: Path, laws: list[str], repeat: int, eng: str) -> list[tuple]:
    sc = load_scenario(path)
    sc = dataclasses.replace(sc, sim=dataclasses.replace(sc.sim, engine=eng))
    run(sc, laws[0], 0)  # compile / load the cache outside the timing
    rows = []
    for law in laws:
        walls = []
        for _ in range(repeat):
            t0 = time.perf_counter()
            result, _ = run(sc, law, 0)
            walls.append(time.perf_counter() - t0)
        t0 = time.perf_counter()
        with tempfile.TemporaryDirectory() as tmp:
            write_recording(
                Path(tmp) / "r.rrd", {law: (load_model(sc.model_path()), result.series)}
            )
        rec = time.perf_counter() - t0
        loop, steps = result.metrics["wall_s"], result.metrics["steps"]
        med = statistics.median(walls)
        name = path.parent.name + "/" + path.stem
        rows.append((name, eng, law, min(walls), med, 1e6 * loop / steps, sc.sim.duration / loop,
                     rec, 100 * rec / med))  # fmt: skip
    return rows


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--laws", default="alg1,alg2,baseline")
    args = ap.parse_args()
    laws = args.laws.split(",")
    plan = [(SCENARIOS[0], "compiled"), (SCENARIOS[0], "python"), (SCENARIOS[1], "python")]
    rows = [r for path, eng in plan for r in time_runs(path, laws, args.repeat, eng)]
    print(
        "100 s simulated = 10 000 control steps at 100 Hz, 100 000 MuJoCo steps; "
        f"repeat {args.repeat}"
    )
    head = (
        "scenario",
        "engine",
        "law",
        "min [s]",
        "median [s]",
        "µs/step",
        "× real time",
        "rrd [s]",
        "rrd [%]",
    )
    print(f"{head[0]:<18} {head[1]:<9} {head[2]:<9} " + " ".join(f"{h:>11}" for h in head[3:]))
    for name, eng, law, mn, med, us, rt, rec, pct in rows:
        print(
            f"{name:<18} {eng:<9} {law:<9} {mn:11.3f} {med:11.3f} {us:11.1f} {rt:11.1f} "
            f"{rec:11.3f} {pct:11.1f}"
        )


if __name__ == "__main__":
    main()

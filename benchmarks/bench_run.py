"""Benchmark: one paper run (f1 circular, 100 s = 10 k control steps, 100 k physics steps),
the arm run of `make run`, and what a Rerun recording adds.

Prints a table of wall time per run and per control step, and the real-time factor, for each
law, then the recording overhead (``send_columns`` of every signal of the run into an .rrd).
Run with ``make bench`` (or ``python benchmarks/bench_run.py --repeat 3``). Timing is
measured here only; no test asserts a time.
"""

from __future__ import annotations

import argparse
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


def time_runs(path: Path, laws: list[str], repeat: int) -> list[tuple]:
    sc = load_scenario(path)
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
        rows.append((path.parent.name + "/" + path.stem, law, min(walls), med, 1e6 * loop / steps,
                     sc.sim.duration / loop, rec, 100 * rec / med))  # fmt: skip
    return rows


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--laws", default="alg1,alg2,baseline")
    args = ap.parse_args()
    rows = [r for path in SCENARIOS for r in time_runs(path, args.laws.split(","), args.repeat)]
    print(
        "100 s simulated = 10 000 control steps at 100 Hz, 100 000 MuJoCo steps; "
        f"repeat {args.repeat}"
    )
    head = (
        "scenario",
        "law",
        "min [s]",
        "median [s]",
        "µs/step",
        "× real time",
        "rrd [s]",
        "rrd [%]",
    )
    print(f"{head[0]:<18} {head[1]:<9} " + " ".join(f"{h:>11}" for h in head[2:]))
    for name, law, mn, med, us, rt, rec, pct in rows:
        print(
            f"{name:<18} {law:<9} {mn:11.3f} {med:11.3f} {us:11.1f} {rt:11.1f} "
            f"{rec:11.3f} {pct:11.1f}"
        )


if __name__ == "__main__":
    main()

"""Benchmark: per-control-step cost versus stack size N and network size ρ.

For each (N, widths) the paper's f1 circular scenario runs with t_Δ = 0, a window of N and a
refresh of 1, so the stack is full after N steps; the per-step cost at full stack is the
median of the recorded per-step wall time (series ``step_wall``) over the M steps after.
Prints a table; run with ``python benchmarks/bench_scaling.py`` (``--quick`` for fewer points).
Expectation: linear in N, no faster than ρ² (the ρ × ρ gain update) per step.
"""

from __future__ import annotations

import argparse
import dataclasses
from pathlib import Path

import numpy as np

from lbcl_mj.runs import run
from lbcl_mj.scenario import load_scenario
from lbcl_mj.sim import build_network

SCENARIO = Path(__file__).resolve().parents[1] / "scenarios" / "paper" / "f1_circular.toml"
M = 50  # extra steps timed at full stack


def per_step(n_stack: int, widths: list[int]) -> float:
    """Median wall time of the M control steps after the stack is full [s]."""
    base = load_scenario(SCENARIO)
    sc = dataclasses.replace(
        base,
        sim=dataclasses.replace(base.sim, duration=(n_stack + M) * base.sim.control_dt),
        stack=dataclasses.replace(base.stack, t_delta=0.0, window=n_stack, refresh=1),
        network=dataclasses.replace(base.network, widths=widths),
    )
    result, _ = run(sc, "alg1", 0)
    return float(np.median(result.series["step_wall"][-M:]))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true")
    args = ap.parse_args()
    stacks = [50, 200, 800] if args.quick else [50, 100, 200, 400, 800]
    nets = (
        [[2, 2, 2], [10, 10], [20, 20]] if args.quick else [[2, 2, 2], [10, 10], [20, 20], [30, 30]]
    )
    base = load_scenario(SCENARIO)
    print(f"{'N':>5} {'widths':>12} {'rho':>6} {'µs/step':>10}")
    for widths in nets:
        rho = build_network(
            dataclasses.replace(base, network=dataclasses.replace(base.network, widths=widths))
        ).rho
        for n in stacks:
            print(f"{n:>5} {widths!s:>12} {rho:>6} {1e6 * per_step(n, widths):>10.1f}", flush=True)


if __name__ == "__main__":
    main()

"""Benchmark: per-control-step cost versus stack size N and network size ρ.

The paper's f1 circular scenario (Algorithm 1) runs with t_Δ = 0, a window of N and a refresh
of 1, so the stack is full after N steps, then M more steps (M = max(N, 500) while ρ ≤ 200,
else N) are timed from the recorded per-step wall time (``step_wall``): its median for "core",
its mean for "monitored" (the monitors fire every 10th step).
Two sweeps: N = 50 … 800 at ρ = 28 (and ρ = 182), and ρ = 28 … ≈ 1 100 at
N = 50 and 200. "core" disables the eigenvalue monitors (``metrics.monitor_every`` huge);
"monitored" keeps the scenario's every-10-steps λmin(ΣΦ′ᵀΦ′) and Γ range (O(ρ³) each).
The last column is the log-log slope against the previous row of the same sweep.
Run with ``python benchmarks/bench_scaling.py`` (``--quick``: fewer points). Expectation:
linear in N and no worse than ρ² per step for the core; no timed test asserts any of this.
"""

from __future__ import annotations

import argparse
import dataclasses
import math
from pathlib import Path

import numpy as np

from lbcl_mj.runs import run
from lbcl_mj.scenario import load_scenario
from lbcl_mj.sim import build_network

SCENARIO = Path(__file__).resolve().parents[1] / "scenarios" / "paper" / "f1_circular.toml"
OFF = 10**9  # monitor_every that never fires after k = 0


def scenario(n_stack: int, timed: int, widths: list[int], monitor_every: int):
    base = load_scenario(SCENARIO)
    sec = dataclasses.replace
    return sec(
        base,
        sim=sec(base.sim, duration=(n_stack + timed) * base.sim.control_dt),
        stack=sec(base.stack, t_delta=0.0, window=n_stack, refresh=1),
        network=sec(base.network, widths=widths),
        metrics=sec(base.metrics, monitor_every=monitor_every),
    )


def per_step(n_stack: int, rho: int, widths: list[int], monitor_every: int) -> float:
    """Wall time per control step at a full stack of ``n_stack`` [s]: median without the
    monitors, mean with them."""
    timed = max(n_stack, 500) if rho <= 200 else n_stack
    result, _ = run(scenario(n_stack, timed, widths, monitor_every), "alg1", 0)
    wall = result.series["step_wall"][n_stack:]
    return float(np.median(wall) if monitor_every == OFF else np.mean(wall))


def sweep(points: list[tuple[int, list[int]]], label: str) -> None:
    base = load_scenario(SCENARIO)
    print(f"\n{label}")
    print(f"{'N':>5} {'widths':>10} {'rho':>6} {'core µs':>11} {'monitored µs':>13} {'slope':>6}")
    prev = None
    for n, widths in points:
        net = dataclasses.replace(base.network, widths=widths)
        rho = build_network(dataclasses.replace(base, network=net)).rho
        core, mon = per_step(n, rho, widths, OFF), per_step(n, rho, widths, 10)
        x = n if label.startswith("N") else rho
        slope = "" if prev is None else f"{math.log(core / prev[1]) / math.log(x / prev[0]):.2f}"
        print(f"{n:>5} {widths!s:>10} {rho:>6} {1e6 * core:>11.1f} {1e6 * mon:>13.1f} {slope:>6}")
        prev = (x, core)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true")
    args = ap.parse_args()
    stacks = [50, 200, 800] if args.quick else [50, 100, 200, 400, 800]
    nets = [[2, 2, 2], [10, 10], [20, 20], [30, 30]]
    per_step(50, 28, [2, 2, 2], OFF)  # compile once, outside the table
    for widths in ([2, 2, 2],) if args.quick else ([2, 2, 2], [10, 10]):
        sweep([(n, widths) for n in stacks], f"N sweep (widths {widths})")
    for n in (50,) if args.quick else (50, 200):
        sweep([(n, w) for w in nets], f"rho sweep (N = {n})")


if __name__ == "__main__":
    main()

"""Benchmark: the learning step and the oracle against their floors, in one call.

One table, each row measured here, back to back, with the floor it is compared with:
- the paper's f1 circular run (Algorithm 1, 100 s, 10 000 control steps): the loop against
  the physics floor (the same 100 000 MuJoCo steps with τ = 0, ``bench_run.floor``), the two
  timed back to back in each of :data:`ROUNDS` rounds — bar 2.8 on the median of the rounds'
  ratios (each round's pair printed below the table);
- one control step at a full stack of N = 200 samples for the networks [10, 10] (ρ = 182)
  and [20, 20] (ρ = 562) and the Panda's n = 7 (ρ = 63): the median step without the
  eigenvalue monitors (``bench_scaling.per_step``) against the physics share of a step — bars
  1 ms and 10 ms;
- the two oracle fits (θ* on Ω and the trajectory, θ*_traj) of the main job's scenario, with
  the laws' warm starts, against scipy's ``least_squares(method="trf")`` on the same problems
  from the same starts (the solver they replaced) — bar 1.5 s for the two.
The first ``make run`` with θ* not yet cached is ``bench_main_job.py``'s (bar 1.5 × its loops
+ 5 s). Run with ``make bench`` (or ``python benchmarks/bench_targets.py``); no test asserts a
time.
"""

from __future__ import annotations

import statistics
import sys
import time
from pathlib import Path

from threadpoolctl import threadpool_limits

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_run import ARM, PAPER, floor, time_law
from bench_scaling import OFF, per_step
from compare_oracle_solvers import scipy_fits

from lbcl_mj.identify.oracle import REGIONS, oracle_for
from lbcl_mj.scenario import load_scenario
from lbcl_mj.sim import build
from lbcl_mj.studies.oracle import warm_starts

PANDA = PAPER.parents[1] / "n_dof" / "panda7dof.toml"
ROUNDS = 5  # the paper loop and its floor, back to back, this many times


def oracle_row(path: Path, repeat: int) -> tuple[float, float]:
    """(the two fits now, the two by scipy), seconds, median of ``repeat`` for ours."""
    sc = load_scenario(path)
    warm = warm_starts(sc)
    with build(sc, "alg1") as setup, threadpool_limits(limits=1, user_api="blas"):  # as fitted
        oracle_for(setup, warm, REGIONS[1])  # compile or load the solver outside the timing
        ours = []
        for _ in range(repeat):
            t0 = time.perf_counter()
            for region in REGIONS:
                oracle_for(setup, warm, region)
            ours.append(time.perf_counter() - t0)
        t0 = time.perf_counter()
        for region in REGIONS:
            scipy_fits(setup, warm, region)
        before = time.perf_counter() - t0
    return statistics.median(ours), before


def paper_pairs(rounds: int) -> list[tuple[float, float]]:
    """(the paper loop, its physics floor) [s] per round, the two back to back; the bar is
    judged on the median of the rounds' ratios. The machine's load drifts over minutes: the
    medians of three loops and then of three floors once read 2.51 and, in the next call on
    the same code, 3.05; the least loop over the least floor, 2.67 and then 3.23 (a busy
    machine slows the loop more than the floor, so the least of each need not be one
    moment's)."""
    return [(time_law(PAPER, "alg1", 1)["loop"], floor(PAPER, 1)) for _ in range(rounds)]


def main() -> None:
    repeat = 3
    rows = []
    pairs = paper_pairs(ROUNDS)
    paper = statistics.median(loop for loop, _ in pairs)
    physics = statistics.median(f for _, f in pairs)
    ratio = statistics.median(loop / f for loop, f in pairs)  # the bar's measure
    rows.append(("paper f1 circular, alg1, loop [s]", paper, physics, "physics", 2.8, ratio))
    step_physics = physics / 1e4  # [s] per control step
    for label, n, widths, rho, bar in (
        ("step, N = 200, ρ = 182 [ms]", 200, [10, 10], 182, 1e-3),
        ("step, N = 200, ρ = 562 [ms]", 200, [20, 20], 562, 10e-3),
    ):
        per_step(n, rho, widths, OFF)  # compile this network's size outside the timing
        t = statistics.median(per_step(n, rho, widths, OFF) for _ in range(repeat))
        rows.append((label, 1e3 * t, 1e3 * step_physics, "physics", 1e3 * bar, None))
    panda = time_law(PANDA, "alg1", repeat)
    panda_physics = floor(PANDA, repeat) / 1e4
    rows.append(("Panda n = 7, ρ = 63, per step [ms]", 1e-3 * panda["us"], 1e3 * panda_physics,
                 "physics", None, None))  # fmt: skip
    ours, before = oracle_row(ARM, repeat)
    rows.append(("oracle, both fits, arm circular [s]", ours, before, "scipy trf", 1.5, None))
    print("issue 24's targets (one call, back to back; make bench)")
    head = ("case", "time", "floor", "against", "ratio", "bar", "met")
    print(f"{head[0]:<38}{head[1]:>10}{head[2]:>10}  {head[3]:<10}{head[4]:>7}{head[5]:>9}  met")
    for label, t, ref, against, bar, ratio in rows:
        if bar is None:
            met, bar_s = "", ""
        elif ratio is not None:  # a bar on the ratio
            met, bar_s = ("yes" if ratio <= bar else "NO"), f"{bar:.2f} ×"
        else:
            met, bar_s = ("yes" if t <= bar else "NO"), f"{bar:.3f}"
        ratio = t / ref if ratio is None else ratio
        print(f"{label:<38}{t:>10.3f}{ref:>10.3f}  {against:<10}{ratio:>7.2f}{bar_s:>9}  {met}")
    loops = ", ".join(f"{loop:.3f}/{f:.3f}" for loop, f in pairs)
    print(f"paper loop / floor in each round [s]: {loops}")
    print("  (the table: the medians of the loops, of the floors, and of the rounds' ratios)")


if __name__ == "__main__":
    main()

"""Benchmark: 100 s runs (10 000 control steps, 100 000 MuJoCo steps) of the paper plant and
the arm through the one loop, the physics floor, and what a recording adds.

Prints, for the paper's f1 circular scenario and the arm's circular scenario, per law: the
wall time of the loop (``wall_s``), of the whole ``run()`` (set-up and scoring included), µs
per control step, the real-time factor, and the arm / paper ratio of the loop; then the floor —
the same 100 000 MuJoCo steps with only the plant's own forces (the drift or friction callback,
τ = 0), stepped as the loop steps them — and what the control and learning step adds over it.
Then the cost per control step for n = 1, 2, 3, 7 joints (Algorithm 1 on the linear axis, the
2-DOF arm, the PUMA's three joints and the 7-DOF Panda, each with the paper's network
[2, 2, 2], so ρ grows only with n). Everything is measured in this one process, back to back,
so the ratios compare like with like. Last, what the maxmin history-stack policy costs per
step against the window, and what the sensing, drive and event models cost with every option
on. Run with ``make bench``; no test asserts a time.
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
import time
from pathlib import Path

import numpy as np

from lbcl_mj.plant import load_model
from lbcl_mj.report.recording import write_recording
from lbcl_mj.runs import run
from lbcl_mj.scenario import load_scenario
from lbcl_mj.sim import build, build_network
from lbcl_mj.sim.loop import collector_paused

ROOT = Path(__file__).resolve().parents[1]
PAPER = ROOT / "scenarios" / "paper" / "f1_circular.toml"
ARM = ROOT / "scenarios" / "arm" / "circular.toml"
N_DOF = ROOT / "scenarios" / "n_dof"
BY_N = (N_DOF / "linear_axis.toml", ARM, N_DOF / "puma3dof.toml", N_DOF / "panda7dof.toml")


def time_law(path: Path, law: str, repeat: int, changes: dict | None = None) -> dict:
    sc = load_scenario(path, changes)
    loops, totals = [], []
    for _ in range(repeat):
        t0 = time.perf_counter()
        result, _ = run(sc, law, 0)
        totals.append(time.perf_counter() - t0)
        loops.append(result.metrics["wall_s"])
    t0 = time.perf_counter()
    with tempfile.TemporaryDirectory() as tmp:
        write_recording(Path(tmp) / "r.rrd", {law: (load_model(sc.model_path()), result.series)})
    steps = result.metrics["steps"]
    loop = statistics.median(loops)
    return {
        "loop": loop,
        "total": statistics.median(totals),
        "us": 1e6 * loop / steps,
        "rt": sc.sim.duration / loop,
        "rrd": time.perf_counter() - t0,
    }


def floor(path: Path, repeat: int) -> float:
    """Wall time of the scenario's physics alone: K control periods of ``advance``, τ = 0,
    stepped as the loop steps them (the garbage collector paused)."""
    sc = load_scenario(path)
    walls = []
    with build(sc, "baseline") as setup:
        plant, qacc = setup.plant, np.empty(setup.plant.n)
        for _ in range(repeat):
            plant.reset(np.array(sc.initial.q), np.array(sc.initial.qd))
            plant.apply(np.zeros(plant.n))
            with collector_paused():  # as the loop steps them
                t0 = time.perf_counter()
                for _ in range(setup.steps):
                    plant.advance(setup.substeps, qacc)
                walls.append(time.perf_counter() - t0)
    return statistics.median(walls)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--laws", default="alg1,alg2,baseline")
    args = ap.parse_args()
    laws = args.laws.split(",")
    for path in (PAPER, ARM):  # compile / load the cache outside the timing
        run(load_scenario(path), laws[0], 0)
    rows = {(p, law): time_law(p, law, args.repeat) for p in (PAPER, ARM) for law in laws}
    floors = {p: floor(p, args.repeat) for p in (PAPER, ARM)}
    print(f"100 s simulated = 10 000 control steps, 100 000 MuJoCo steps; median of {args.repeat}")
    head = ("scenario", "law", "loop [s]", "run() [s]", "µs/step", "× real time", "rrd [s]")
    print(f"{head[0]:<18} {head[1]:<9} " + " ".join(f"{h:>11}" for h in head[2:]))
    for (path, law), r in rows.items():
        name = path.parent.name + "/" + path.stem
        print(
            f"{name:<18} {law:<9} {r['loop']:11.3f} {r['total']:11.3f} {r['us']:11.1f} "
            f"{r['rt']:11.1f} {r['rrd']:11.3f}"
        )
    for law in laws:
        ratio = rows[ARM, law]["loop"] / rows[PAPER, law]["loop"]
        print(f"arm / paper loop time, {law}: {ratio:.2f}")
    for path, f in floors.items():
        name = path.parent.name + "/" + path.stem
        learn = rows[path, laws[0]]["loop"] - f
        print(
            f"floor {name}: physics alone {f:.3f} s ({1e6 * f / 1e4:.1f} µs per control "
            f"step); {laws[0]} adds {learn:.3f} s ({1e6 * learn / 1e4:.1f} µs per step)"
        )
    by_n(args.repeat)
    by_policy(args.repeat)
    by_sensing(args.repeat)


def by_policy(repeat: int) -> None:
    """What the maxmin stack policy costs per control step (lbcl_mj/stack/maxmin.py)."""
    print("\nhistory-stack policy, alg1, 200 samples, 100 s")
    print(f"{'scenario':<22} {'policy':<8} {'loop [s]':>9} {'µs/step':>9} {'+ µs/step':>10}")
    for path in (PAPER, ARM):
        rows = {
            p: time_law(path, "alg1", repeat, {"stack.policy": p}) for p in ("window", "maxmin")
        }
        name = path.parent.name + "/" + path.stem
        for policy, r in rows.items():
            extra = r["us"] - rows["window"]["us"]
            print(f"{name:<22} {policy:<8} {r['loop']:>9.3f} {r['us']:>9.1f} {extra:>10.1f}")


SENSING_ON = {  # every [sensing] option on (sim/measure.py)
    "sensing.position_noise": 1e-4,
    "sensing.counts": 65536,
    "sensing.velocity": "difference",
    "sensing.filter_order": 2,
    "sensing.cutoff_hz": 30.0,
    "sensing.delay": 2,
}
EVERYTHING_ON = {  # and every [actuation] and [events] option (sim/actuate.py, sim/events.py)
    **SENSING_ON,
    "actuation.torque_noise": 0.01,
    "actuation.delay": 1,
    "actuation.ripple": 0.02,
    "events.payload_mass": 0.5,
    "events.payload_time": 50.0,
    "events.disturbance": "sine",
    "events.disturbance_torque": [0.2, 0.1],
    "events.disturbance_hz": 0.5,
}


def by_sensing(repeat: int) -> None:
    """What the measurement, drive and event models cost per run, against the exact default:
    the loop alone and the whole run() (a payload adds the loaded arm's truth and scoring)."""
    print("\nsensing, drive and events, alg1, arm circular, 100 s")
    exact = time_law(ARM, "alg1", repeat)
    print(f"{'exact (default)':<28} loop {exact['loop']:.3f} s, run {exact['total']:.3f} s")
    for name, changes in (("every sensing option", SENSING_ON), ("every option", EVERYTHING_ON)):
        r = time_law(ARM, "alg1", repeat, changes)
        print(
            f"{name:<28} loop {r['loop']:.3f} s ({r['loop'] / exact['loop']:.3f}×), "
            f"run {r['total']:.3f} s ({r['total'] / exact['total']:.3f}×)"
        )


def by_n(repeat: int) -> None:
    """µs per control step of Algorithm 1 for n = 1, 2, 3, 7 joints, and the physics floor."""
    print("\nper control step, alg1, network [2, 2, 2], full stack of 200 samples")
    print(f"{'scenario':<22} {'n':>3} {'rho':>5} {'loop µs/step':>13} {'physics µs/step':>16}")
    for path in BY_N:
        sc = load_scenario(path)
        run(sc, "alg1", 0)  # compile this network's size outside the timing
        r = time_law(path, "alg1", repeat)
        n = len(sc.initial.q)
        phys = 1e6 * floor(path, repeat) / 1e4
        name = path.parent.name + "/" + path.stem
        print(f"{name:<22} {n:>3} {build_network(sc, n).rho:>5} {r['us']:>13.1f} {phys:>16.1f}")


if __name__ == "__main__":
    main()

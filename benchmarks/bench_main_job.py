"""Benchmark: the main job, ``make run`` (``lbcl-mj compare scenarios/arm/circular.toml``), as a
user meets it, and the first compile.

Each measurement is a fresh ``lbcl-mj`` process, timed from outside:
- the first compile: ``lbcl-mj compile`` with an empty numba cache (what ``make`` does once);
- ``make run`` with the oracle's θ* not yet cached (the first run of a scenario), then again
  with it cached — the warm main job. Beside each: its phases (results.json ``phases_s``), the
  sum of its three runs' loop times (``wall_s``) and the bar ``1.5 × loops + 5 s``; and the
  bar from the same three loops run alone, one after the other, in this process (``alone``):
  inside ``compare`` the loops share the cores with the other tasks of its pool and run
  slower, which loosens the first bar — the second is the one that does not move with the
  schedule.

``--against PATH --rounds N``: the warm main job of this checkout and of the checkout at PATH
(``python -m lbcl_mj`` with that checkout first on the path, its own scenario file),
alternately in fresh processes (A B A B …, so a machine's drift reaches both alike), after an
untimed run of each that compiles and caches θ*; prints each round and the median of the
per-round ratios this / PATH.

``--load N`` keeps N busy processes running meanwhile (a loaded machine: N = 2 fills both
cores); ``--rounds N`` repeats (loops alone, first run, warm run), each round against the bar
of its own loops alone, and counts the rounds whose first run is within it. Run with
``make bench``; no test asserts a time.
"""

from __future__ import annotations

import argparse
import json
import multiprocessing
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
LBCL = Path(sys.executable).with_name("lbcl-mj")
SCENARIO = ROOT / "scenarios" / "arm" / "circular.toml"


def timed(args: list[str], env: dict[str, str]) -> float:
    """Seconds of one ``lbcl-mj`` process (its output discarded; a failure raises)."""
    t0 = time.perf_counter()
    subprocess.run(
        [str(LBCL), *args],
        cwd=ROOT,
        env=env,
        check=True,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    return time.perf_counter() - t0


def first_compile(env: dict[str, str]) -> float:
    with tempfile.TemporaryDirectory(prefix="numba_") as cache:
        return timed(["compile"], {**env, "NUMBA_CACHE_DIR": cache})


def main_job(env: dict[str, str], out: Path, alone: float) -> dict:
    total = timed(["compare", str(SCENARIO), "--out", str(out)], env)
    res = json.loads((out / "results.json").read_text())
    loops = sum(m["wall_s"] for ms in res["runs"].values() for m in ms)
    return {
        "total": total,
        "loops": loops,
        "bar": 1.5 * loops + 5,
        "alone": alone,
        "bar_alone": 1.5 * alone + 5,
        "phases": res["phases_s"],
    }


def loops_alone() -> float:
    """The three laws' loops of the main job's scenario, one after the other, here [s]."""
    from lbcl_mj.laws import law_names
    from lbcl_mj.runs import run, warm_up
    from lbcl_mj.scenario import load_scenario

    sc = load_scenario(SCENARIO)
    warm_up(sc)
    return sum(run(sc, law, sc.seed)[0].metrics["wall_s"] for law in law_names())


def warm_of(checkout: Path, out: Path, cache: Path) -> float:
    """One warm main job of ``checkout`` (its own package and scenario file) [s]."""
    env = {**os.environ, "PYTHONPATH": str(checkout), "LBCL_MJ_CACHE": str(cache)}
    scenario = checkout / "scenarios" / "arm" / "circular.toml"
    t0 = time.perf_counter()
    subprocess.run(
        [sys.executable, "-m", "lbcl_mj", "compare", str(scenario), "--out", str(out), "-q"],
        cwd=checkout,  # `python -m` puts the working folder first on the path
        env=env,
        check=True,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    return time.perf_counter() - t0


def against(other: Path, rounds: int) -> None:
    """The A/B of the module docstring."""
    pairs = []
    with tempfile.TemporaryDirectory(prefix="bench_ab_main_") as tmp:
        tmp_path = Path(tmp)
        sides = {"this": ROOT, "other": other}
        for name, checkout in sides.items():  # compile or load; θ* cached
            warm_of(checkout, tmp_path / f"{name}_warm", tmp_path / f"cache_{name}")
        for i in range(rounds):
            t = {
                name: warm_of(checkout, tmp_path / f"{name}{i}", tmp_path / f"cache_{name}")
                for name, checkout in sides.items()
            }
            pairs.append(t)
            print(
                f"round {i + 1}: this {t['this']:.2f} s, {other} {t['other']:.2f} s, "
                f"ratio {t['this'] / t['other']:.3f}"
            )
    ratios = sorted(t["this"] / t["other"] for t in pairs)
    med = (
        ratios[len(ratios) // 2] if len(ratios) % 2 else sum(ratios[len(ratios) // 2 - 1 :][:2]) / 2
    )
    print(
        f"median ratio this / {other}: {med:.3f} over {rounds} rounds "
        f"(range {ratios[0]:.3f}–{ratios[-1]:.3f})"
    )


def _busy() -> None:
    while True:
        pass


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--load", type=int, default=0, help="busy processes meanwhile")
    ap.add_argument("--no-compile", action="store_true", help="skip the first-compile timing")
    ap.add_argument("--rounds", type=int, default=1, help="rounds of (alone, first, warm)")
    ap.add_argument("--against", type=Path, help="another checkout: the warm main job's A/B")
    args = ap.parse_args()
    if args.against is not None:
        against(args.against.resolve(), args.rounds)
        return
    busy = [multiprocessing.Process(target=_busy, daemon=True) for _ in range(args.load)]
    for p in busy:
        p.start()
    rounds = []
    try:
        with tempfile.TemporaryDirectory(prefix="bench_main_") as tmp:
            base = {**os.environ, "LBCL_MJ_CACHE": str(Path(tmp) / "oracle")}
            timed(["compile"], base)  # the control step compiled (or loaded) before timing
            for i in range(args.rounds):  # each round's bars from its own loops alone
                env = {**os.environ, "LBCL_MJ_CACHE": str(Path(tmp) / f"oracle{i}")}
                alone = loops_alone()
                rounds.append(
                    {
                        "oracle not cached": main_job(env, Path(tmp) / f"a{i}", alone),
                        "warm (make run)": main_job(env, Path(tmp) / f"b{i}", alone),
                    }
                )
            compile_s = None if args.no_compile else first_compile(base)
    finally:
        for p in busy:
            p.terminate()
    for rows in rounds:
        report(rows, args.load)
    if len(rounds) > 1:
        first = [r["oracle not cached"] for r in rounds]
        met = sum(r["total"] <= r["bar_alone"] for r in first)
        print(f"first run within its round's alone bar in {met} of {len(rounds)} rounds")
    if compile_s is not None:
        print(f"first compile (lbcl-mj compile, empty numba cache): {compile_s:.1f} s")


def report(rows: dict[str, dict], load: int) -> None:
    print(f"make run = lbcl-mj compare {SCENARIO.relative_to(ROOT)}; {load} busy processes")
    phases = list(next(iter(rows.values()))["phases"])
    head = ["", "total [s]", "loops [s]", "bar [s]", "within", "alone [s]", "bar [s]", "within"]
    head += phases
    print(f"{head[0]:<18}" + "".join(f"{h:>11}" for h in head[1:]))
    for name, r in rows.items():
        ok = "yes" if r["total"] <= r["bar"] else "NO"
        ok_alone = "yes" if r["total"] <= r["bar_alone"] else "NO"
        cells = [f"{r['total']:.2f}", f"{r['loops']:.2f}", f"{r['bar']:.2f}", ok]
        cells += [f"{r['alone']:.2f}", f"{r['bar_alone']:.2f}", ok_alone]
        cells += [f"{r['phases'][p]:.2f}" for p in phases]
        print(f"{name:<18}" + "".join(f"{c:>11}" for c in cells))


if __name__ == "__main__":
    main()

"""One run end to end: scenario + law + seed (or a given θ̂(0)) → the loop, the truth's score
after it, the metrics (D6) — and its files."""

from __future__ import annotations

import dataclasses
import platform
import time
from collections.abc import Callable
from dataclasses import dataclass
from importlib import metadata
from pathlib import Path
from typing import Any

import numpy as np

from lbcl_mj.errors import ConfigError
from lbcl_mj.identify.bands import BandSet, band_metrics, bands_of, coverage
from lbcl_mj.identify.fe import fe_metrics
from lbcl_mj.io import write_json, write_npy, write_npz
from lbcl_mj.plant.integration import EARLY, early_divergence, gap_cause
from lbcl_mj.scenario import Scenario
from lbcl_mj.scoring.metrics import (
    recovery_metrics,
    run_metrics,
    tracking_metrics,
    validity_metrics,
)
from lbcl_mj.scoring.truth import UNITS as SCORED_UNITS
from lbcl_mj.scoring.truth import prepare_scoring, score
from lbcl_mj.scoring.verdict import verdict
from lbcl_mj.sim import Setup, Simulated, build, divergence_reason, initial_theta, simulate
from lbcl_mj.sim.events import event_time
from lbcl_mj.stack.layout import UNITS as RECORD_UNITS
from lbcl_mj.version import __version__

Array = np.ndarray


@dataclass
class RunResult:
    """What one run produced: metrics, the recorded and scored series, θ̂(T), how it ended."""

    metrics: dict[str, float | int | bool | str | None]
    series: dict[str, Array]
    theta_final: Array
    diverged: bool = False
    reason: str | None = None
    interrupted: bool = False
    extra: Any = None  # what run(..., after=) computed on the run's setup
    bands: BandSet | None = None  # the run's banded test set (identify/bands.py)


NPY_MAGIC = b"\x93NUMPY"  # the first bytes of every .npy file


def load_theta0(path: str | Path, rho: int) -> Array:
    """θ̂(0) from a ``.npy`` holding one real vector of length ρ; a clear error otherwise."""
    path = Path(path)
    if not path.is_file():
        raise ConfigError(f"--theta0 {path}: file not found")
    with path.open("rb") as fh:
        head = fh.read(len(NPY_MAGIC))
    if head[:2] == b"PK":
        raise ConfigError(
            f"--theta0 {path}: a .npz archive; expected a .npy holding one vector "
            "(numpy.save(path, theta))"
        )
    if head != NPY_MAGIC:
        raise ConfigError(
            f"--theta0 {path}: not a .npy file (no .npy header); expected a .npy "
            "holding one vector of length ρ (numpy.save(path, theta))"
        )
    try:
        theta = np.load(path, allow_pickle=False)
    except (ValueError, OSError) as exc:
        raise ConfigError(f"--theta0 {path}: not a readable .npy array ({exc})") from None
    if theta.dtype.kind not in "fiu":
        raise ConfigError(f"--theta0 {path}: holds {theta.dtype} values; expected real numbers")
    theta = theta.astype(float).reshape(-1) if theta.size == rho else theta
    if theta.shape != (rho,):
        raise ConfigError(
            f"--theta0 {path}: θ̂(0) must be a vector of length ρ = {rho}, got shape {theta.shape}"
        )
    if not np.all(np.isfinite(theta)):
        raise ConfigError(f"--theta0 {path}: θ̂(0) contains non-finite values")
    return theta


def run(
    sc: Scenario,
    law: str | None = None,
    seed: int | None = None,
    theta0: Array | None = None,
    after: Callable[[Setup, RunResult], Any] | None = None,
) -> tuple[RunResult, Array]:
    """Simulate and score; θ̂(0) is ``theta0`` if given, else drawn from ``seed`` (default: the
    scenario's). Returns the result and the θ̂(0) used. ``after(setup, result)`` runs in the
    run's own setup before it closes (a comparator on the run's record), its value kept in
    ``result.extra``."""
    seed = sc.seed if seed is None else seed  # θ̂(0)'s draw, and the sensing noise's stream
    with build(sc, law, seed) as setup:
        if theta0 is None:
            theta0 = initial_theta(sc, setup.net, seed)
        elif np.shape(theta0) != (setup.net.rho,):
            raise ConfigError(f"θ̂(0) must have length ρ = {setup.net.rho}, got {np.shape(theta0)}")
        theta0 = np.asarray(theta0, dtype=float)
        sim = simulate(setup, theta0, compile_also=prepare_scoring)
        result = finish(setup, sim)
        if after is not None:
            result.extra = after(setup, result)
        return result, theta0


def whole(result: RunResult) -> RunResult:
    """``result`` — or KeyboardInterrupt when Ctrl-C cut the run short (the loop stops
    cleanly and returns what it has, sim/loop.py): a partial run is no study's result, so
    every run made for a study (its jobs, the oracle's warm starts, a probe) stops the study
    instead of going on with it."""
    if result.interrupted:
        raise KeyboardInterrupt
    return result


def finish(setup: Setup, sim: Simulated) -> RunResult:
    """The truth's score of the loop's record (scoring/truth.py) and the run's metrics (D6)."""
    sc = setup.scenario
    series = score(setup, sim.series)
    metrics = run_metrics(series, sc.stack.t_delta, setup.final_f_ot)
    if not np.isfinite(metrics["rms_e_settled"]):  # a run that ends before SETTLED: none
        metrics["rms_e_settled"] = None
    metrics.update(
        fe_metrics(
            series["t"],
            series["stack_lambda_min"],
            series["stack_rank"],
            sc.metrics.lambda_e,
            setup.net.rho,
            setup.law.has_stack,
        )
    )
    for key in ("gamma_eig_min", "gamma_eig_max"):  # Γ's spectrum at the end (last monitor)
        known = series[key][np.isfinite(series[key])]
        metrics[f"{key}_final"] = float(known[-1]) if len(known) else float("nan")
    t_event = event_time(sc)
    if t_event is not None and len(series["t"]) and t_event <= series["t"][-1]:
        metrics.update(recovery_metrics(series, t_event))
    bands = bands_of(setup, series)  # f̂ = Φ(·, θ̂(T)) by distance from the data
    metrics.update(band_metrics(bands, setup.net.forward(bands.X, sim.theta_final)))
    metrics.update(coverage(bands))
    reason = divergence_reason(sim.code, sc.sim.max_state)
    if reason is not None and len(series["t"]) <= EARLY and hasattr(setup.plant, "model"):
        reason += early_divergence(setup.plant.model, np.asarray(sc.initial.q, dtype=float))
    m = sc.metrics
    metrics.update(
        validity_metrics(
            series, m.truth_tolerance, m.integration_tolerance, setup.plant.first_order
        )
    )
    metrics["integration_cause"] = None
    if not metrics["integration_valid"] and np.any(np.isfinite(series["integration_gap"])):
        k = int(np.nanargmax(series["integration_gap"] / series["truth_scale"]))
        metrics["integration_cause"] = gap_cause(setup.plant.model, series["q"][k])
    metrics.update(tracking_metrics(series, np.asarray(sc.reference.offset or 0.0)))
    metrics.update(
        final_theta_norm=float(np.linalg.norm(sim.theta_final)),
        diverged=reason is not None,
        divergence_reason=reason,
        interrupted=sim.interrupted,
        steps=len(series["t"]),
        steps_planned=setup.steps,
        saturated_steps=sim.saturated_steps,
        saturated_share=sim.saturated_steps / max(len(series["t"]), 1),
        mujoco_warnings=sim.mujoco_warnings,
        wall_s=sim.wall_s,  # the loop alone [s]
        compile_s=sim.compile_s,  # compiling (or loading) the step and the scoring [s]
        step_compiled=sim.step_compiled,  # this process compiled the step (numba's record)
    )
    return RunResult(
        metrics, series, sim.theta_final, reason is not None, reason, sim.interrupted, bands=bands
    )


_warm: set[str] = set()  # the stack policies whose compiled code this process has loaded


def warm_up(sc: Scenario) -> float:
    """One control step of ``sc`` in this process: compiles (or loads from numba's cache)
    everything a run runs compiled — one compile serves every scenario and law, and a maxmin
    stack adds its refresh — so that forked pool workers inherit it instead of each compiling
    it. Returns its seconds (0 when this process has done it before for ``sc``'s stack
    policy, the one choice that compiles code of its own)."""
    if sc.stack.policy in _warm:
        return 0.0
    one = dataclasses.replace(sc, sim=dataclasses.replace(sc.sim, duration=sc.sim.control_dt))
    t0 = time.perf_counter()
    run(one)
    _warm.add(sc.stack.policy)
    return time.perf_counter() - t0


PACKAGES = ("mujoco", "numpy", "pin", "numba", "scipy", "rerun-sdk", "matplotlib", "pandas")


def environment() -> dict[str, str]:
    """The versions of everything that can change a number (or a figure), and Python's."""
    out = {"lbcl_mj": __version__}
    for name in PACKAGES:
        try:
            out[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            out[name] = "not installed"
    out["python"] = platform.python_version()
    return out


def run_record(
    sc: Scenario, law: str, seed: int | None, result: RunResult, theta0_source: str
) -> dict[str, Any]:
    """The content of ``results.json``: metrics, how the run ended, what its score means
    (``verdict``, scoring/verdict.py) and the resolved scenario."""
    return {
        **result.metrics,
        "verdict": verdict(result.metrics),
        "law": law,
        "seed": seed,
        "theta0": theta0_source,
        "scenario": sc.to_dict(),
        "scenario_dir": sc.base_dir,  # what the scenario's relative paths are relative to
        "environment": environment(),
    }


UNITS: dict[str, str] = {**RECORD_UNITS, **SCORED_UNITS}  # every series' unit (a run's files)
RUN_FILES = ("series.npz", "theta0.npy", "theta_final.npy", "results.json")  # write_run's


def write_run(out: str | Path, record: dict[str, Any], result: RunResult, theta0: Array) -> None:
    """Write results.json, series.npz, theta0.npy and theta_final.npy into ``out``, atomically."""
    out = Path(out)
    write_npz(out / "series.npz", result.series)
    write_npy(out / "theta0.npy", theta0)
    write_npy(out / "theta_final.npy", result.theta_final)
    write_json(out / "results.json", record)  # last: its presence marks a complete write

"""What a run will need, checked when its scenario loads — before anything runs or is written.

A run records every control step (the step's signals, θ̂ and MuJoCo's q̈), keeps the history
stack and evaluates the network on it every step, holds Γ and Γ⁻¹ (ρ × ρ), and scores the
off-trajectory points at every step. :func:`run_bytes` adds these up per scenario key;
:func:`check_budget` refuses a scenario whose total — with the process's own
:data:`PROCESS` — exceeds :data:`LIMIT_GB` GiB (set
``LBCL_MJ_MAX_RUN_GB`` to change it), naming the key that needs the most and the figure.
A duration shorter than one control step is refused too (it would score nothing).
"""

from __future__ import annotations

import os

from lbcl_mj.errors import ScenarioError
from lbcl_mj.scenario.schema import Scenario
from lbcl_mj.stack.layout import SCA, VEC, sample_width

GiB = 2**30
LIMIT_GB = float(os.environ.get("LBCL_MJ_MAX_RUN_GB", "4"))  # per run [GiB]
F64 = 8  # bytes per number
# the process itself before any run's arrays: Python, numpy, MuJoCo, Pinocchio and the
# compiled step loaded (a short arm run's peak RSS, 270 MiB, rounded up) [bytes]
PROCESS = 300 * 2**20


def network_size(n: int, widths: list[int]) -> tuple[int, int, int]:
    """(ρ, layers, widest layer) of the network 2n → widths → n (network/dnn.py)."""
    rows, cols = [2 * n + 1] + [w + 1 for w in widths], [*widths, n]
    return sum(r * c for r, c in zip(rows, cols, strict=True)), len(rows), max(rows + cols)


def run_bytes(sc: Scenario, n: int) -> dict[str, float]:
    """Bytes a run needs, attributed to the key that sets each part."""
    rho, layers, width = network_size(n, sc.network.widths)
    K = sc.sim.duration / sc.sim.control_dt  # control steps
    W, P = sc.stack.window, sc.metrics.offtraj_points
    per_step = len(VEC) * n + len(SCA) + rho + 4 * n + 1  # record, θ̂, q̈, noises, clock
    scored = 4 * n + 6 + layers  # f, Δ̃, residual, off-trajectory error, ‖θ̂‖ (scoring/truth.py)
    sample = sample_width(n, rho, sc.stack.reevaluate)
    return {
        "sim.duration": K * (2 * per_step + scored) * F64,  # the record and its copy
        "stack.window": (2 * W * sample + W * n * (rho + 1) + 4 * layers * width * W) * F64,
        # Γ⁻¹, L, the candidate, the bound test, S, [S, Jt ε], the Kronecker Gram's work (≈ ρ²
        # at N = 200), one to spare
        "network.widths": 8 * (rho + 1) ** 2 * F64,
        "metrics.offtraj_points": (3 * n + 2 * layers * width) * P * F64,
    }


def oracle_bytes(sc: Scenario, n: int) -> float:
    """The offline fit's dense Jacobian (points·n × ρ) and the solver's copies of it."""
    rho = network_size(n, sc.network.widths)[0]
    points = sc.oracle.omega_points + sc.oracle.trajectory_points
    return 3 * (points * n + rho) * rho * F64


def check_oracle_budget(sc: Scenario, n: int, path: str) -> None:
    """The oracle fit of ``compare`` under the same limit, named by ``oracle.omega_points``."""
    need = oracle_bytes(sc, n)
    if need > LIMIT_GB * GiB:
        limit = f"the limit is {LIMIT_GB:g} GiB (environment LBCL_MJ_MAX_RUN_GB)"
        raise ScenarioError(
            path,
            "oracle.omega_points",
            f"the oracle fit would need ≈ {need / GiB:.3g} GiB of memory; {limit}",
        )


def check_budget(sc: Scenario, n: int, path: str) -> None:
    """Refuse a scenario that scores nothing, or needs more memory than the limit."""
    if sc.sim.duration < sc.sim.control_dt * (1 - 1e-9):
        what = f"control period (sim.control_dt = {sc.sim.control_dt:g} s)"
        raise ScenarioError(
            path, "sim.duration", f"{sc.sim.duration:g} s is shorter than one {what}"
        )
    parts = run_bytes(sc, n)
    total = PROCESS + sum(parts.values())  # the limit is the process's, not the arrays'
    if total > LIMIT_GB * GiB:
        key = max(parts, key=parts.get)
        limit = f"the limit is {LIMIT_GB:g} GiB per run (environment LBCL_MJ_MAX_RUN_GB)"
        raise ScenarioError(
            path,
            key,
            f"this run would need ≈ {total / GiB:.3g} GiB of memory ({key} alone "
            f"{parts[key] / GiB:.3g} GiB, the process itself {PROCESS / GiB:.2g}); {limit}",
        )

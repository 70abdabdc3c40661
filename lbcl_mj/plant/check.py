"""Does the ground truth describe the plant? Pinocchio's f + u against MuJoCo's q̈.

Two checks on an arm MJCF: random states (q ~ U(−π, π), q̇ ~ U(−3, 3) rad/s,
u ~ U(−20, 20) rad/s², τ = M(q)u clipped to ctrlrange) and the states along a short closed-loop
run (baseline law, circular reference). Each returns max |q̈_MuJoCo − (f + u)| [rad/s²], where
q̈_MuJoCo is ``qacc`` after ``mj_forward`` with the plant's own forces.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np

from lbcl_mj.plant.input_map import input_map
from lbcl_mj.plant.mujoco_plant import MujocoPlant
from lbcl_mj.plant.truth import ArmTruth
from lbcl_mj.scenario import InitialConfig, PlantConfig, Scenario, SimConfig


def residual_random_states(path: str | Path, n_states: int = 200, seed: int = 0) -> float:
    """max |q̈ − (f + u)| over random states and inputs."""
    truth = ArmTruth(path)
    plant = MujocoPlant(path, 1e-3, truth.force, "mass_matrix", truth.native)
    rng = np.random.default_rng(seed)
    worst = 0.0
    for _ in range(n_states):
        q, qd = rng.uniform(-np.pi, np.pi, truth.n), rng.uniform(-3.0, 3.0, truth.n)
        plant.reset(q, qd)
        plant.prepare()
        tau, u, _ = input_map(plant.M, rng.uniform(-20.0, 20.0, truth.n), plant.tau_min,
                              plant.tau_max)  # fmt: skip
        worst = max(worst, float(np.max(np.abs(plant.qacc(tau) - (truth.f_one(q, qd) + u)))))
    plant.close()
    return worst


def residual_along_run(path: str | Path, duration: float = 10.0) -> float:
    """max |q̈ − (f + u)| at every control step of a baseline run on the circular reference."""
    from lbcl_mj.runs import run  # late: runs imports the simulation, which imports plant

    sc = Scenario(
        name="check-truth",
        law="baseline",
        sim=SimConfig(duration=duration),
        plant=PlantConfig(kind="arm", model=str(Path(path).resolve())),
        initial=InitialConfig(q=[0.8, -0.2]),
    )
    result, _ = run(dataclasses.replace(sc, source=str(path)))
    return float(result.metrics["truth_residual_max"])

"""Everything a run needs, built once from a scenario (no state that changes during a run)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from lbcl_mj.laws import Law, effective_gains, get_law
from lbcl_mj.network import DNN
from lbcl_mj.observer import INPUT_SIGNS
from lbcl_mj.plant import ArmTruth, MujocoPlant, PaperDrift
from lbcl_mj.reference import SumOfSines, sum_of_sines
from lbcl_mj.scenario import Scenario

Array = np.ndarray


@dataclass(frozen=True)
class Setup:
    scenario: Scenario
    law: Law
    net: DNN
    plant: MujocoPlant
    truth: PaperDrift | ArmTruth  # f(X), batched, for scoring
    reference: SumOfSines
    input_sign: float  # observer E1: +1 corrected, −1 printed
    gamma1: float  # as the law uses it (0 for the baseline)
    gamma2: float
    eps: float  # projection boundary layer ε
    steps: int  # control steps K
    substeps: int  # physics steps per control step
    X_ot: Array  # off-trajectory test points (P, 2n)
    f_ot: Array  # f(X_ot), (P, n)


def offtraj_points(sc: Scenario, n_in: int) -> Array:
    """The fixed off-trajectory test set (D6): its own seed, independent of the run seed."""
    m = sc.metrics
    rng = np.random.default_rng(m.offtraj_seed)
    return rng.uniform(m.offtraj_low, m.offtraj_high, size=(m.offtraj_points, n_in))


def initial_theta(sc: Scenario, net: DNN, seed: int) -> Array:
    """θ̂(0) ~ U(theta_low, theta_high)^ρ from ``default_rng(seed)`` (shared across laws)."""
    return net.init_theta(np.random.default_rng(seed), sc.initial.theta_low, sc.initial.theta_high)


def build_network(sc: Scenario, n: int = 2) -> DNN:
    return DNN(2 * n, sc.network.widths, n, sc.network.activation)


def build_plant(sc: Scenario) -> tuple[MujocoPlant, PaperDrift | ArmTruth]:
    """The MuJoCo plant and its ground truth: analytic f (paper) or Pinocchio (arm)."""
    if sc.plant.kind == "arm":
        truth = ArmTruth(sc.model_path())
        return MujocoPlant(
            sc.model_path(), sc.sim.physics_dt, truth.force, "mass_matrix", truth.native
        ), truth
    truth = PaperDrift(sc.plant.drift)
    return MujocoPlant(
        sc.model_path(), sc.sim.physics_dt, truth.force, "identity", truth.native
    ), truth


def build(sc: Scenario, law_name: str | None = None) -> Setup:
    """Assemble the run from a validated scenario."""
    law = get_law(law_name or sc.law)
    plant, truth = build_plant(sc)
    net = build_network(sc, plant.n)
    ref = sc.reference
    g = sc.gains
    gamma1, gamma2 = effective_gains(law, g.gamma1, g.gamma2)
    X_ot = offtraj_points(sc, net.n_in)
    return Setup(
        scenario=sc,
        law=law,
        net=net,
        plant=plant,
        truth=truth,
        reference=sum_of_sines(ref.amplitude, ref.omega, ref.phase, ref.offset),
        input_sign=INPUT_SIGNS[sc.observer.input_sign],
        gamma1=gamma1,
        gamma2=gamma2,
        eps=sc.projection.epsilon_frac * sc.projection.theta_bar**2,
        steps=round(sc.sim.duration / sc.sim.control_dt),
        substeps=round(sc.sim.control_dt / sc.sim.physics_dt),
        X_ot=X_ot,
        f_ot=truth(X_ot),
    )

"""A case where the answer is known: a plant whose f is exactly representable by the network,
f = Φ(·, θ_true), under a rich multisine — a plant kind registered here in the test suite alone
(the family of plant kinds, plant/kinds/), with its force written from Python each step."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pytest
from conftest import PAPER

from lbcl_mj import DNN
from lbcl_mj.plant.kinds import KINDS, register_kind
from lbcl_mj.plant.kinds.paper import PAPER as PAPER_KIND
from lbcl_mj.runs import run
from lbcl_mj.scenario import load_scenario

WIDTHS = [2, 2, 2]


class NetworkDrift:
    """f(X) = Φ(X, θ_true) of the scenario's own network."""

    adds_force, native, n = True, None, 2

    def __init__(self, theta: np.ndarray) -> None:
        self.net = DNN(4, WIDTHS, 2, backend="numpy")
        self.theta = theta

    def __call__(self, X):
        return self.net.forward(np.asarray(X, dtype=float), self.theta)

    def force(self, q, v):
        return self.net.forward(np.concatenate([q, v])[None], self.theta)[0]


@dataclass(frozen=True)
class NetworkKind:
    theta: tuple[float, ...]
    name: str = "network"
    input_map: str = "identity"
    rigid_body: bool = False

    def check(self, compiled, options):
        return PAPER_KIND.check(compiled, options)  # the same double integrator

    def truth(self, compiled, options):
        return NetworkDrift(np.array(self.theta))


THETA_TRUE = np.random.default_rng(123).uniform(-1.0, 1.0, DNN(4, WIDTHS, 2).rho)
MULTISINE = {
    "plant.kind": "network",
    "sim.physics_dt": 0.01,  # Euler at the control step: the force is written from Python
    "reference.amplitude": [[0.35, 0.2, 0.1], [0.35, 0.2, 0.1]],
    "reference.omega": [[0.63, 1.71, 2.93], [0.87, 2.19, 3.37]],
    "reference.phase": [[1.5707963267948966, 0.0, 0.0], [0.0, 1.0, 2.0]],
    "initial.q": [0.35, 0.3],
}


@pytest.fixture(scope="module")
def network_kind():
    KINDS.pop("network", None)
    register_kind(NetworkKind(tuple(THETA_TRUE)))
    yield
    KINDS.pop("network")


def test_the_plant_is_the_network_and_algorithm_1_learns_it_near_the_data(network_kind):
    sc = load_scenario(PAPER / "f1_circular.toml", MULTISINE)
    result, _ = run(sc, "alg1", 0)
    m = result.metrics
    assert m["truth_valid"] and not m["diverged"] and m["truth_residual_max"] < 1e-9
    rel_near = m["f_band0"] / m["f_band0_zero"]
    rel_far = m["f_band3"] / m["f_band3_zero"]
    # measured at seed 0: 0.074 near the data, 0.163 beyond 0.6 — not the 0.05 the issue
    # hoped for (docs/diagnostics.md, "A known answer")
    assert rel_near < 0.1 and rel_near < 0.6 * rel_far, (rel_near, rel_far)
    net = DNN(4, WIDTHS, 2, backend="numpy")
    X = np.random.default_rng(0).uniform(-1, 1, (500, 4))
    gap = np.linalg.norm(net.forward(X, result.theta_final) - net.forward(X, THETA_TRUE), axis=1)
    zero = np.linalg.norm(net.forward(X, THETA_TRUE), axis=1)
    assert gap.mean() < 0.2 * zero.mean()  # measured 0.096 against 0.78: near Φ(·, θ_true)
    base = run(sc, "baseline", 0)[0].metrics
    assert m["f_band0"] < base["f_band0"]  # and nearer than the baseline (0.074 vs 0.175)


def test_with_the_exact_acceleration_the_law_alone_meets_the_target(network_kind):
    """Where the error comes from: the same plant with the exact q̈ in the stack (the oracle
    of ``stack.acceleration = "exact"``) — Algorithm 1's near-data error falls below 0.05 of
    ‖f‖ (measured 0.024 at seed 0; 0.010 without σ-modification and dither), against the
    whole system's 0.074 with the observer's Δ̂: the floor is the observer's, not the law's."""
    sc = load_scenario(PAPER / "f1_circular.toml", {**MULTISINE, "stack.acceleration": "exact"})
    assert any("DIAGNOSTIC (an oracle)" in note for note in sc.notes)
    exact = run(sc, "alg1", 0)[0].metrics
    observed = run(load_scenario(PAPER / "f1_circular.toml", MULTISINE), "alg1", 0)[0].metrics
    rel = {k: m["f_band0"] / m["f_band0_zero"] for k, m in (("exact", exact), ("obs", observed))}
    assert rel["exact"] < 0.05 and rel["exact"] < 0.5 * rel["obs"], rel

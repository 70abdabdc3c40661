"""The RBF comparator (network/rbf.py): the compiled kernel against its NumPy reference, its
Jacobian by finite differences, the feature rule, the exact FE quantity, and a known answer —
f in the features' span, learned by the concurrent-learning law with the exact acceleration."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pytest
from conftest import PAPER

from lbcl_mj.network.rbf import RBF, rbf_for
from lbcl_mj.plant.kinds import KINDS, register_kind
from lbcl_mj.plant.kinds.paper import PAPER as PAPER_KIND
from lbcl_mj.runs import run
from lbcl_mj.scenario import load_scenario
from lbcl_mj.sim import build, offtraj_points


def some_rbf(M: int = 14, n_in: int = 4, n_out: int = 2, seed: int = 0) -> RBF:
    rng = np.random.default_rng(seed)
    points = rng.uniform(-1, 1, (2000, n_in)) * np.arange(1, n_in + 1)
    lo, hi = -np.arange(1, n_in + 1.0), np.arange(1, n_in + 1.0)
    return rbf_for(points, lo, hi, M * n_out, n_out, output_scale=np.linspace(1, 2, n_out))


def test_kernel_equals_the_numpy_reference():
    net = some_rbf()
    rng = np.random.default_rng(1)
    X, theta = rng.uniform(-2, 2, (37, 4)), rng.normal(size=net.rho)
    phi, J = net.forward_jacobian(X, theta)
    phi_ref, J_ref = net.reference(X, theta)
    np.testing.assert_allclose(phi, phi_ref, rtol=1e-12, atol=1e-14)
    np.testing.assert_allclose(J, J_ref, rtol=1e-12, atol=1e-14)
    assert phi.shape == (37, 2) and J.shape == (37, 2, net.rho) and net.rho == 28
    np.testing.assert_array_equal(net.forward(X, np.zeros(net.rho)), 0.0)  # f̂ ≡ 0 at θ = 0


def test_jacobian_by_finite_differences():
    net = some_rbf(M=6, n_in=3, n_out=2)
    rng = np.random.default_rng(2)
    X, theta = rng.uniform(-1, 1, (5, 3)), rng.normal(size=net.rho)
    J = net.jacobian(X, theta)
    h = 1e-6
    for r in range(net.rho):
        e = np.zeros(net.rho)
        e[r] = h
        fd = (net.forward(X, theta + e) - net.forward(X, theta - e)) / (2 * h)
        np.testing.assert_allclose(J[:, :, r], fd, rtol=1e-7, atol=1e-9)
    psi = net.features(X)  # and the features themselves against their definition
    d = (X[:, None, :] - net.centres[None]) / net.halfwidth
    np.testing.assert_allclose(psi, np.exp(-(d**2).sum(2) / (2 * net.sigma**2)), rtol=1e-14)


def test_the_feature_rule_is_deterministic_and_covers_omega():
    a, b = some_rbf(), some_rbf()
    np.testing.assert_array_equal(a.centres, b.centres)
    assert a.sigma == b.sigma > 0 and a.M == 14
    lo, hi = -np.arange(1, 5.0), np.arange(1, 5.0)
    assert np.all(a.centres >= lo) and np.all(a.centres <= hi)
    d = np.linalg.norm((a.centres[:, None] - a.centres[None]) / a.halfwidth, axis=2)
    np.fill_diagonal(d, np.inf)
    assert a.sigma == pytest.approx(d.min(axis=1).mean(), rel=1e-12)


def test_the_stack_information_is_exactly_the_kronecker_of_the_features():
    """ΣΦ′ᵢᵀΦ′ᵢ = I_n ⊗ Σψᵢψᵢᵀ (unit output scale): the FE condition of a linear model."""
    net = RBF(some_rbf().centres, some_rbf().halfwidth, some_rbf().sigma, 2)
    X = np.random.default_rng(3).uniform(-1, 1, (50, 4))
    J = net.jacobian(X, np.zeros(net.rho))
    S = np.einsum("inr,ins->rs", J, J)
    psi = net.features(X)
    np.testing.assert_allclose(S, np.kron(np.eye(2), psi.T @ psi), rtol=1e-12, atol=1e-13)


def test_the_law_runs_the_rbf_model_from_zero_with_the_dnns_weight_count():
    sc = load_scenario(PAPER / "f1_circular.toml", {"sim.duration": 2.0})
    with build(sc, "rbf_cl") as setup:
        assert isinstance(setup.net, RBF) and setup.net.rho == 28
        points = offtraj_points(sc, 4, 10)
        assert np.all(np.abs(points) <= 1.0)
    result, theta0 = run(sc, "rbf_cl", 0)
    assert np.array_equal(theta0, np.zeros(28)) and not result.metrics["diverged"]
    assert result.metrics["rho"] == 28


class FeatureDrift:
    """f(X) = Φ_RBF(X, θ_true) of the scenario's own RBF comparator."""

    adds_force, native, n = True, None, 2

    def __init__(self, net: RBF, theta: np.ndarray) -> None:
        self.net, self.theta = net, theta

    def __call__(self, X):
        return self.net.reference(np.asarray(X, dtype=float), self.theta, False)[0]

    def force(self, q, v):
        return self(np.concatenate([q, v])[None])[0]


@dataclass(frozen=True)
class FeatureKind:
    name: str = "rbf_span"
    input_map: str = "identity"
    rigid_body: bool = False

    def check(self, compiled, options):
        return PAPER_KIND.check(compiled, options)  # the paper's double integrator

    def truth(self, compiled, options):
        net, theta = FEATURES["net"], FEATURES["theta"]
        return FeatureDrift(net, theta)


FEATURES: dict = {}
MULTISINE = {
    "plant.kind": "rbf_span",
    "sim.physics_dt": 0.01,  # Euler at the control step: the force is written from Python
    "sim.duration": 200.0,
    "reference.amplitude": [[0.35, 0.2, 0.1], [0.35, 0.2, 0.1]],
    "reference.omega": [[0.63, 1.71, 2.93], [0.87, 2.19, 3.37]],
    "reference.phase": [[1.5707963267948966, 0.0, 0.0], [0.0, 1.0, 2.0]],
    "initial.q": [0.35, 0.3],
    "stack.acceleration": "exact",
    "gains.Gamma0": 100.0,  # a gain on the tuning grid (at the paper's 1: 29 %, see the test)
    "gains.gamma2": 0.0,  # no σ-modification and no dither: the law alone
    "gains.gamma3": 0.0,
}


@pytest.fixture
def feature_kind():
    base = load_scenario(PAPER / "f1_circular.toml")
    with build(base, "rbf_cl") as setup:
        FEATURES["net"] = setup.net
    FEATURES["theta"] = np.random.default_rng(7).uniform(-1.0, 1.0, FEATURES["net"].rho)
    KINDS.pop("rbf_span", None)
    register_kind(FeatureKind())
    yield
    KINDS.pop("rbf_span")


def test_rbf_cl_recovers_weights_in_its_span_with_the_exact_acceleration(feature_kind):
    """f = Yθ_true with the comparator's own features, a rich multisine, the exact q̈ in the
    stack: the concurrent-learning law recovers θ_true to < 1 % (measured 0.64 % at 200 s with
    Γ(0) = 100·I; at the paper's Γ(0) = I the weakly excited features — λmin/λmax of Σψψᵀ
    along the run ≈ 7e-6 — leave 29 %, with the function near the data within 1 %)."""
    sc = load_scenario(PAPER / "f1_circular.toml", MULTISINE)
    result, _ = run(sc, "rbf_cl", 0)
    m = result.metrics
    assert m["truth_valid"] and not m["diverged"]
    theta = FEATURES["theta"]
    error = np.linalg.norm(result.theta_final - theta) / np.linalg.norm(theta)
    assert error < 0.01, error

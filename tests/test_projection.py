"""Smooth projection: θ̂ stays in Π_ε = {‖θ‖ ≤ √(θ̄² + ε)}, also under large discrete steps."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from lbcl_mj.laws import PLACEMENTS, outer_radius, smooth_projection, theta_step

THETA_BAR = 100.0
EPS = 0.1 * THETA_BAR**2  # the D3 default
RADIUS = outer_radius(THETA_BAR, EPS)


def random_spd(rng: np.random.Generator, rho: int) -> np.ndarray:
    A = rng.normal(size=(rho, rho))
    w = np.exp(rng.uniform(np.log(1e-3), np.log(1e3), rho))
    Q, _ = np.linalg.qr(A)
    return (Q * w) @ Q.T


def chol_of_inverse(Gamma: np.ndarray) -> np.ndarray:
    """The laws' form of Γ: the Cholesky factor of Γ⁻¹ (laws/gain.py)."""
    return np.linalg.cholesky(np.linalg.inv(Gamma))


@settings(max_examples=300, deadline=None)
@given(
    seed=st.integers(0, 2**32 - 1),
    radius_frac=st.floats(0.0, 1.0),
    step=st.floats(1e-4, 1e4),
    dt=st.sampled_from([1e-3, 1e-2, 1.0]),
    placement=st.sampled_from(["proj", "gamma", "none"]),
)
def test_discrete_update_never_leaves_the_set(seed, radius_frac, step, dt, placement):
    rng = np.random.default_rng(seed)
    rho = int(rng.integers(2, 40))
    theta = rng.normal(size=rho)
    theta *= radius_frac * RADIUS / np.linalg.norm(theta)
    tau = rng.normal(size=rho) * step  # any direction, any size
    Gamma = random_spd(rng, rho)
    new = theta_step(
        theta,
        tau,
        chol_of_inverse(Gamma),
        float(rng.normal()) * step,
        PLACEMENTS.index(placement),
        THETA_BAR,
        EPS,
        dt,
    )
    assert np.linalg.norm(new) <= RADIUS * (1 + 1e-12)


@settings(max_examples=200, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), depth=st.floats(0.0, 1.0))
def test_continuous_flow_points_inward_on_the_boundary_layer(seed, depth):
    """d𝒫/dt = ∇𝒫ᵀ Proj(v) = (1 − c)∇𝒫ᵀv ≤ 0 ... and = 0 at the outer boundary."""
    rng = np.random.default_rng(seed)
    rho = 12
    r = np.sqrt(THETA_BAR**2 + depth * EPS)  # 𝒫(θ) = depth·ε
    theta = rng.normal(size=rho)
    theta *= r / np.linalg.norm(theta)
    v = rng.normal(size=rho) * 10
    Gamma = random_spd(rng, rho)
    p = smooth_projection(theta, v, chol_of_inverse(Gamma), THETA_BAR, EPS)
    grad = 2 * theta
    gv = grad @ v
    expected = gv if gv <= 0 else (1 - min(1.0, depth)) * gv
    assert np.isclose(grad @ p, expected, rtol=1e-9, atol=1e-9 * abs(gv))


def test_projection_is_identity_inside_the_ball():
    rng = np.random.default_rng(0)
    theta = rng.normal(size=5)
    theta *= 0.99 * THETA_BAR / np.linalg.norm(theta)
    v = rng.normal(size=5)
    assert np.array_equal(smooth_projection(theta, v, np.eye(5), THETA_BAR, EPS), v)


def test_projection_keeps_outward_motion_off_at_the_outer_boundary():
    theta = np.array([RADIUS, 0.0])
    v = np.array([5.0, 1.0])
    p = smooth_projection(theta, v, np.eye(2), THETA_BAR, EPS)
    np.testing.assert_allclose(p, [0.0, 1.0], atol=1e-12)

"""The network's symmetries: permuting or sign-flipping hidden units leaves Φ unchanged, and
the aligned weight distance takes them out exactly."""

from __future__ import annotations

import numpy as np
import pytest

from lbcl_mj import DNN
from lbcl_mj.network.symmetry import align, aligned_distance, permute


def scrambled(net, theta, rng, signs: bool):
    out = theta.copy()
    for layer, w in enumerate(net.widths, start=1):
        flips = rng.choice([-1.0, 1.0], w) if signs else np.ones(w)
        out = permute(net, out, layer, rng.permutation(w), flips)
    return out


@pytest.mark.parametrize(
    ("widths", "activation"),
    [([2, 2, 2], "tanh"), ([2, 2, 2, 2], "tanh"), ([6, 4], "tanh"), ([4, 4], "sigmoid")],
)
def test_a_permuted_and_sign_flipped_theta_star_is_at_distance_zero(widths, activation):
    rng = np.random.default_rng(3)
    net = DNN(4, widths, 2, activation, backend="numpy")
    star = rng.uniform(-1, 1, net.rho)
    copy = scrambled(net, star, rng, signs=activation == "tanh")
    X = rng.uniform(-1, 1, (64, 4))
    np.testing.assert_allclose(net.forward(X, copy), net.forward(X, star), atol=1e-14)
    assert np.linalg.norm(copy - star) > 1.0  # far apart in raw weights …
    assert aligned_distance(net, copy, star) == pytest.approx(0.0, abs=1e-12)  # … the same net
    np.testing.assert_allclose(
        net.forward(X, align(net, copy, star)), net.forward(X, star), atol=1e-14
    )


def test_the_aligned_distance_is_never_larger_than_the_raw_one_and_keeps_phi():
    rng = np.random.default_rng(4)
    net = DNN(4, [3, 3], 2, "tanh", backend="numpy")
    X = rng.uniform(-1, 1, (32, 4))
    for _ in range(20):
        a, b = rng.uniform(-2, 2, net.rho), rng.uniform(-2, 2, net.rho)
        assert aligned_distance(net, a, b) <= np.linalg.norm(a - b) + 1e-12
        np.testing.assert_allclose(net.forward(X, align(net, a, b)), net.forward(X, a), atol=1e-13)


def test_sign_flips_are_no_symmetry_of_a_sigmoid_network():
    rng = np.random.default_rng(5)
    net = DNN(4, [3], 2, "sigmoid", backend="numpy")
    theta, X = rng.uniform(-1, 1, net.rho), rng.uniform(-1, 1, (16, 4))
    flipped = permute(net, theta, 1, np.arange(3), np.array([-1.0, 1.0, 1.0]))
    assert np.abs(net.forward(X, flipped) - net.forward(X, theta)).max() > 1e-3

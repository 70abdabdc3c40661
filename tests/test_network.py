"""Φ and Φ′: finite differences, the column-major layout, Φ(X, 0) = 0, batching."""

from __future__ import annotations

import numpy as np
import pytest

from lbcl_mj import DNN, ConfigError

ARCHS = [
    ((2, 2, 2), "tanh"),  # the paper's D1 network, ρ = 28
    ((5, 3), "sigmoid"),
    ((4, 4, 4, 4), "swish"),
    ((), "tanh"),  # no hidden layer: Φ = v_0ᵀ X_a
    ((10, 10), "tanh"),
]


def central_difference(net: DNN, X: np.ndarray, theta: np.ndarray, h: float = 1e-6) -> np.ndarray:
    cols = []
    for i in range(net.rho):
        d = np.zeros(net.rho)
        d[i] = h
        cols.append((net.forward(X, theta + d) - net.forward(X, theta - d)) / (2 * h))
    return np.stack(cols, axis=-1)


@pytest.mark.parametrize(("widths", "act"), ARCHS)
def test_jacobian_matches_central_differences(widths, act):
    rng = np.random.default_rng(1)
    net = DNN(4, widths, 2, act)
    theta = rng.uniform(-1, 1, net.rho)
    X = rng.uniform(-2, 2, (9, 4))
    J = net.jacobian(X, theta)
    assert J.shape == (9, 2, net.rho)
    np.testing.assert_allclose(J, central_difference(net, X, theta), atol=1e-6, rtol=0)


def test_paper_network_has_rho_28():
    assert DNN(4, [2, 2, 2], 2).rho == 28


@pytest.mark.parametrize(("widths", "act"), ARCHS)
def test_zero_weights_give_zero_output(widths, act):
    net = DNN(4, widths, 2, act)
    X = np.random.default_rng(2).normal(size=(5, 4)) * 10
    assert np.array_equal(net.forward(X, np.zeros(net.rho)), np.zeros((5, 2)))


def test_theta_is_column_major_vec():
    """θ = vec(v_0): entry v_0[r, c] sits at r + c·L_0; Φ′ = I ⊗ X_aᵀ for a linear net."""
    net = DNN(3, [], 2)
    theta = np.arange(net.rho, dtype=float)
    (v0,) = net.unflatten(theta)
    assert v0.shape == (4, 2)
    assert v0[1, 0] == 1 and v0[0, 1] == 4  # columns stacked
    X = np.array([[0.5, -1.0, 2.0]])
    Xa = np.append(X[0], 1.0)
    np.testing.assert_array_equal(net.forward(X, theta)[0], v0.T @ Xa)
    np.testing.assert_array_equal(net.jacobian(X, theta)[0], np.kron(np.eye(2), Xa[None, :]))
    np.testing.assert_array_equal(net.flatten(net.unflatten(theta)), theta)


def test_batched_equals_row_by_row():
    rng = np.random.default_rng(3)
    net = DNN(4, [3, 2], 2)
    theta = rng.uniform(-1, 1, net.rho)
    X = rng.uniform(-1, 1, (6, 4))
    phi, J = net.forward_jacobian(X, theta)
    for i in range(6):
        p1, J1 = net.forward_jacobian(X[i : i + 1], theta)
        np.testing.assert_allclose(phi[i], p1[0], rtol=0, atol=1e-15)
        np.testing.assert_allclose(J[i], J1[0], rtol=0, atol=1e-15)


@pytest.mark.parametrize(
    "kwargs",
    [
        {"n_in": 0, "widths": [2], "n_out": 2},
        {"n_in": 4, "widths": [0], "n_out": 2},
        {"n_in": 4, "widths": [2], "n_out": 2, "activation": "relu"},
    ],
)
def test_bad_arguments_raise_config_error(kwargs):
    with pytest.raises(ConfigError):
        DNN(**kwargs)


def test_wrong_theta_or_input_shape_is_a_clear_error():
    net = DNN(4, [2], 2)
    with pytest.raises(ConfigError, match="θ must have shape"):
        net.forward(np.zeros((1, 4)), np.zeros(net.rho + 1))
    with pytest.raises(ConfigError, match="X must have shape"):
        net.forward(np.zeros((1, 3)), np.zeros(net.rho))


@pytest.mark.parametrize(("widths", "act"), ARCHS)
def test_compiled_kernel_matches_the_numpy_reference(widths, act):
    """The numba kernel and the numpy path agree to 1e-12 (Φ and Φ′)."""
    pytest.importorskip("numba")
    rng = np.random.default_rng(4)
    ref = DNN(4, widths, 2, act, backend="numpy")
    fast = DNN(4, widths, 2, act, backend="numba")
    theta = rng.uniform(-1, 1, ref.rho)
    X = rng.uniform(-2, 2, (201, 4))
    p0, J0 = ref.forward_jacobian(X, theta)
    p1, J1 = fast.forward_jacobian(X, theta)
    np.testing.assert_allclose(p1, p0, rtol=0, atol=1e-12)
    np.testing.assert_allclose(J1, J0, rtol=0, atol=1e-12)
    np.testing.assert_allclose(fast.forward(X, theta), p0, rtol=0, atol=1e-12)


def test_scaled_network_kernel_equals_numpy_and_its_jacobian_is_the_derivative():
    """Fixed input/output scaling: Φ = s_out ⊙ Φ̃((X − c) ⊙ s_in): the compiled kernel equals the
    numpy path to 1e-12, Φ′ is ∂Φ/∂θ by finite differences, and Φ(X, 0) = 0 still."""
    rng = np.random.default_rng(7)
    scaling = {
        "input_center": rng.uniform(-1, 1, 6),
        "input_halfwidth": rng.uniform(0.5, 3, 6),
        "output_scale": rng.uniform(2, 30, 3),
    }
    fast = DNN(6, [3, 4], 3, "tanh", "numba", **scaling)
    ref = DNN(6, [3, 4], 3, "tanh", "numpy", **scaling)
    X, theta = rng.uniform(-2, 2, (9, 6)), rng.uniform(-1, 1, fast.rho)
    phi, jac = fast.forward_jacobian(X, theta)
    phi_ref, jac_ref = ref.forward_jacobian(X, theta)
    np.testing.assert_allclose(phi, phi_ref, rtol=0, atol=1e-12)
    np.testing.assert_allclose(jac, jac_ref, rtol=0, atol=1e-12)
    h = 1e-6
    for i in rng.choice(fast.rho, 6, replace=False):
        d = np.zeros(fast.rho)
        d[i] = h
        fd = (fast.forward(X, theta + d) - fast.forward(X, theta - d)) / (2 * h)
        np.testing.assert_allclose(jac[:, :, i], fd, rtol=1e-6, atol=1e-6)
    assert np.array_equal(fast.forward(X, np.zeros(fast.rho)), np.zeros((9, 3)))
    unscaled = DNN(6, [3, 4], 3, "tanh", "numba")
    Xs = (X - scaling["input_center"]) / scaling["input_halfwidth"]
    np.testing.assert_allclose(
        phi, scaling["output_scale"] * unscaled.forward(Xs, theta), rtol=1e-12, atol=1e-12
    )

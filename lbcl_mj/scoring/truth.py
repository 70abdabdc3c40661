"""The truth scores after the loop: what the plant did, against what f really is.

The loop records what it measured and did at every control step — the true and the measured
q, q̇, u, τ, Φ(X̂, θ̂), Δ̂, θ̂ and MuJoCo's q̈ under the held τ — and nothing else. Here, in
batch, with the same definitions as decision D6, on the *true* state:

- f(X_k) on the recorded states (the paper's drift, or Pinocchio for an arm) — Pinocchio never
  runs inside the control step;
- Δ̃_k = f(X_k) + u_k − Δ̂_k (the observer's error) and the truth residual
  max_j |q̈_MuJoCo,k − (f(X_k) + u_k)|_j: how exactly the truth describes the plant — u_k the
  u that reached the arm (``u_applied``: the command, unless ``[actuation]`` or ``[events]``
  say otherwise); the integration gap |Δq̇/h − q̈_MuJoCo| of each control step's first
  physics step;
- the off-trajectory error mean_j ‖f(X_OT,j) − Φ(X_OT,j, θ̂_k)‖ at every step, with f(X_OT)
  evaluated once per setup (``Setup.f_ot``);
- f is always the truth of the moment: after a payload change (sim/events.py) the loaded
  arm's (``Setup.segments``);
- ‖θ̂_k‖ in total and per layer.
"""

from __future__ import annotations

import numpy as np

from lbcl_mj._jit import entry, specialized
from lbcl_mj.network.kernel import forward_jacobian_kernel
from lbcl_mj.scoring.metrics import offtraj_error

Array = np.ndarray
UNITS = {  # of what scoring adds, and of the loop's other series (layout.UNITS: the record's)
    "theta": "-",
    "qacc": "rad/s²",
    "qvel_first": "rad/s",
    "truth_scale": "rad/s²",
    "integration_gap": "rad/s²",
    "step_wall": "s",
    "f": "rad/s²",
    "delta_tilde": "rad/s²",
    "truth_residual": "rad/s²",
    "f_off_err": "rad/s²",
    "theta_norm": "-",
    "theta_layer_norm": "-",
}


@entry
def offtraj_errors(X_ot, f_ot, thetas, net, act) -> Array:
    """mean_j ‖f(X_OT,j) − Φ(X_OT,j, θ_k)‖ for every row θ_k of ``thetas`` (D6); ``net`` the
    network's kernel arguments (``DNN.kernel_args()``)."""
    out = np.empty(thetas.shape[0])
    for k in range(thetas.shape[0]):
        phi = forward_jacobian_kernel(X_ot, thetas[k], net, act, False)[0]
        out[k] = offtraj_error(f_ot, phi)
    return out


def _offtraj_args(setup, thetas: Array, f_ot: Array | None = None) -> tuple:
    net = setup.net
    return (
        np.ascontiguousarray(setup.X_ot),
        np.ascontiguousarray(setup.f_ot if f_ot is None else f_ot),
        np.ascontiguousarray(thetas),
        net.kernel_args(),
        net.act_id,
    )


def linear_offtraj_errors(net, X_ot: Array, f_ot: Array, thetas: Array) -> Array:
    """:func:`offtraj_errors` of a model linear in θ (Φ = Y(X)θ, network/rbf.py,
    network/regressor.py): Y(X_OT) once, then every θ_k by one product — the per-θ kernel
    would evaluate the features again for each of the run's steps."""
    Y = net.jacobian(X_ot, np.zeros(net.rho))  # (P, n, ρ)
    out = np.empty(len(thetas))
    for a in range(0, len(thetas), 500):
        phi = np.einsum("pnr,kr->kpn", Y, thetas[a : a + 500])
        out[a : a + 500] = np.mean(np.linalg.norm(f_ot[None] - phi, axis=2), axis=1)
    return out


def prepare_scoring(setup) -> None:
    """Compile (or load) the batch scoring, and the network's kernel the scores at T call,
    before the loop, so that no clock includes it."""
    theta = np.zeros((1, setup.net.rho))
    specialized(offtraj_errors, *_offtraj_args(setup, theta))
    setup.net.forward(setup.X_ot[:1], theta[0])  # the DNN's compiled kernel, one point


def truth_scale(qacc: Array) -> Array:
    """max(1, max_j |q̈_j|) per step [rad/s²]: what the truth and integration rules scale
    their tolerance by — the rounding of M⁻¹(…) grows with |q̈|, an absolute floor of 1 keeps
    small accelerations to the absolute tolerance (docs/decisions.md, "The truth rule")."""
    if not len(qacc):
        return np.zeros(0)
    return np.maximum(1.0, np.max(np.abs(qacc), axis=1))


def integration_gap(qvel_first: Array, qd: Array, qacc: Array, h: float) -> Array:
    """max_j |(q̇ after the first physics step − q̇)/h − q̈_MuJoCo|_j per step [rad/s²]: zero
    for an explicit Euler step, the implicit damping's share for MuJoCo's Euler with
    ``eulerdamp`` (and for implicitfast) — what the q̈ residual cannot see. Not for RK4, whose
    velocity step averages four stage accelerations (O(h q⃛) from q̈ by design, accurate to
    O(h⁴) for the continuous dynamics): there the rule does not apply."""
    if not len(qacc):
        return np.zeros(0)
    return np.max(np.abs((qvel_first - qd) / h - qacc), axis=1)


def truth_residual(qacc: Array, f: Array, u: Array) -> Array:
    """max_j |q̈_MuJoCo − (f + u)|_j per step [rad/s²] (NaN where q̈ was not reached)."""
    return np.max(np.abs(qacc - (f + u)), axis=1) if len(f) else np.zeros(0)


def score(setup, series: dict[str, Array]) -> dict[str, Array]:
    """The recorded series plus the truth's: f, delta_tilde, truth_residual, f_off_err,
    theta_norm, theta_layer_norm."""
    net = setup.net
    X = np.hstack([series["q"], series["qd"]])
    thetas = np.ascontiguousarray(series["theta"])
    f, off = np.zeros((len(X), net.n_out)), np.zeros(len(X))
    parts = setup.segments()  # the truth of the moment: one f, or two around a payload
    for i, (k0, truth, f_ot) in enumerate(parts):
        k1 = parts[i + 1][0] if i + 1 < len(parts) else len(X)
        if k1 > k0:
            f[k0:k1] = truth(X[k0:k1])
            if getattr(net, "linear", False):
                off[k0:k1] = linear_offtraj_errors(net, setup.X_ot, f_ot, thetas[k0:k1])
            else:
                off[k0:k1] = offtraj_errors(*_offtraj_args(setup, thetas[k0:k1], f_ot))
    layers = [np.linalg.norm(thetas[:, sl], axis=1) for sl in net.layer_slices()]
    return {
        **series,
        "f": f,
        "delta_tilde": f + series["u_applied"] - series["delta_hat"],  # ẍ = f + u as applied
        "truth_residual": truth_residual(series["qacc"], f, series["u_applied"]),
        "truth_scale": truth_scale(series["qacc"]),
        "integration_gap": integration_gap(
            series["qvel_first"], series["qd"], series["qacc"], setup.plant.model.opt.timestep
        )
        if setup.plant.first_order
        else np.full(len(X), np.nan),  # RK4: no first-order step to compare (scoring/metrics.py)
        "f_off_err": off,
        "theta_norm": np.linalg.norm(thetas, axis=1),
        "theta_layer_norm": np.stack(layers, axis=1).reshape(len(thetas), len(layers)),
    }

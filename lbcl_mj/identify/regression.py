"""The regression setting of Sec. II: learn f from y(t) = f(x(t)) + δ(t) (eq. mapping f).

No plant and no controller: the input x(t) = [x_d(t); ẋ_d(t)] is the scenario's reference, f
its plant's truth, and δ(t) = δ̄ [sin(3.7 t); cos(2.9 t)] / √2 a bounded disturbance
(‖δ‖ ≤ δ̄ = ``regression.disturbance``). Samples (x_i, y_i) enter the history stack of the control
loop (``lbcl_mj.stack.history``: sliding window, snapshot refreshed as in ``[stack]``) from t = 0
(y is measured: no observer, no t_Δ). Laws, all
stepped by explicit Euler at ``sim.control_dt`` and kept in Θ by the smooth projection:
- ``nlr1`` (eq. NLR_ImplementableUpdate1): θ̂̇ = proj(γ1 Σ Φ′ᵢᵀ(y_i − Φ(x_i, θ̂)) − γ2 θ̂);
- ``nlr2`` (eq. NLR_ImplementableUpdate2): θ̂̇ = proj(γ1 Σ Φ′ᵢᵀ(y_i − s Φ′ᵢ θ̂) − γ2 θ̂) with
  s = +1. Erratum E3: the paper prints y_i + Φ′ᵢθ̂; since Φ(x, 0) = 0, y_i − Φ(x_i, θ̂) ≈
  y_i − Φ′ᵢθ̂ and the analytical form (NLR_AnalyticalUpdate2.1) follows only with the minus.
  ``regression.nlr2_sign = "printed"`` keeps s = −1;
- ``gradient`` (eq. Gradient Estimator): θ̂̇ = proj(Γ(Φ′ᵀ(x, θ̂) ỹ − σ θ̂)), Γ = g I, on the
  current sample only. Erratum E4: the paper prints −ΓΦ′ᵀỹ; the negative gradient of
  ‖y − Φ‖² is +2Φ′ᵀỹ, so the printed sign ascends the loss.
Reported over time: the function distance to the oracle fit, mean over the test points of
‖Φ(·, θ̂) − Φ(·, θ*)‖ (θ* from identify/oracle.py; the identification measure), ‖θ̂ − θ*‖ (in
weight space, kept for results.json), and the function error on the trajectory
‖f(x) − Φ(x, θ̂)‖ and off it (mean over the test points, D6).
"""

from __future__ import annotations

import math

import numpy as np

from lbcl_mj.errors import ConfigError
from lbcl_mj.laws.projection import clip_to_set, smooth_projection
from lbcl_mj.scoring.metrics import offtraj_error
from lbcl_mj.stack.history import new_stack, snapshot, stack_record

Array = np.ndarray
LAWS = ("nlr1", "nlr2", "gradient")
LABELS = {  # how reports and figures name them
    "nlr1": "NLR law 1",
    "nlr2": "NLR law 2",
    "gradient": "gradient estimator",
}


def disturbance(t: float, bound: float) -> Array:
    """δ(t), ‖δ(t)‖ ≤ bound [rad/s²]."""
    return bound * np.array([math.sin(3.7 * t), math.cos(2.9 * t)]) / math.sqrt(2.0)


def nlr_rate(law: str, y_i, phi_i, jac_i, theta, gamma1, gamma2, sign: float = 1.0) -> Array:
    """The bracket of eqs. NLR_ImplementableUpdate1 / 2 (before proj)."""
    N, n, rho = jac_i.shape
    J = jac_i.reshape(N * n, rho)
    pred = phi_i if law == "nlr1" else sign * (J @ theta).reshape(N, n)
    return gamma1 * (J.T @ (y_i - pred).ravel()) - gamma2 * theta


def gradient_rate(y, phi, jac, theta, gain: float, sigma: float) -> Array:
    """Γ(Φ′ᵀ ỹ − σ θ̂), Γ = gain·I (eq. Gradient Estimator, sign corrected)."""
    return gain * (jac.T @ (y - phi) - sigma * theta)


def regress(setup, law: str, theta0: Array, theta_star: Array) -> dict[str, Array]:
    """Run one law of the regression setting; returns the series over time."""
    if law not in LAWS:
        raise ConfigError(f"unknown regression law {law!r}; expected one of {LAWS}")
    sc, net = setup.scenario, setup.net
    rg, dt, K = sc.regression, sc.sim.control_dt, setup.steps
    sign = 1.0 if rg.nlr2_sign == "corrected" else -1.0
    stack = new_stack(sc.stack.window, sc.stack.refresh, net.n_in + net.n_out)
    theta, eye = np.array(theta0, dtype=float), np.eye(net.rho)
    out = {k: np.full(K, np.nan) for k in ("t", "theta_err", "f_err", "f_off_err", "f_dist")}
    phi_star = net.forward(setup.X_ot, theta_star)  # Φ(X_OT, θ*): the function distance's anchor
    for k in range(K):
        t = k * dt
        x = np.concatenate(setup.reference(t)[:2])
        f = setup.truth(x[None])[0]
        y = f + disturbance(t, rg.disturbance)
        phi, jac = net.forward_jacobian(x[None], theta)
        out["t"][k], out["theta_err"][k] = t, np.linalg.norm(theta - theta_star)
        out["f_err"][k] = np.linalg.norm(f - phi[0])
        phi_ot = net.forward(setup.X_ot, theta)
        out["f_off_err"][k] = offtraj_error(setup.f_ot, phi_ot)
        out["f_dist"][k] = offtraj_error(phi_star, phi_ot)  # mean ‖Φ(·, θ̂) − Φ(·, θ*)‖
        stack_record(stack, np.concatenate((x, y)), sc.stack.refresh)
        rows = snapshot(stack)
        if law == "gradient":
            rate = gradient_rate(y, phi[0], jac[0], theta, rg.gradient_gain, rg.sigma)
        elif len(rows):
            phi_i, jac_i = net.forward_jacobian(rows[:, : net.n_in], theta)
            y_i = rows[:, net.n_in :]
            rate = nlr_rate(law, y_i, phi_i, jac_i, theta, rg.gamma1, rg.gamma2, sign)
        else:
            rate = -rg.gamma2 * theta
        v = smooth_projection(theta, rate, eye, sc.projection.theta_bar, setup.eps)
        theta = clip_to_set(theta + dt * v, sc.projection.theta_bar, setup.eps)
        if not np.all(np.isfinite(theta)):
            break
    return out


def summary(series: dict[str, Array]) -> dict[str, float]:
    """RMS over time of the function errors, and the final parameter / function errors."""
    ok = np.isfinite(series["theta_err"])
    return {
        "rms_f": float(np.sqrt(np.mean(series["f_err"][ok] ** 2))),
        "rms_f_offtraj": float(np.sqrt(np.mean(series["f_off_err"][ok] ** 2))),
        "theta_err_initial": float(series["theta_err"][0]),
        "theta_err_final": float(series["theta_err"][ok][-1]),
        "f_dist_initial": float(series["f_dist"][0]),
        "f_dist_final": float(series["f_dist"][ok][-1]),
        "f_off_err_final": float(series["f_off_err"][ok][-1]),
        "diverged": bool(not ok.all()),
    }

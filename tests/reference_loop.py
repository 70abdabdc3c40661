"""An independent reference loop: the paper's equations in plain NumPy, written from the paper
(Secs. III–IV, VI) and docs/decisions.md — not from sim/step.py — as MuJoCo's ``rollout`` tests
keep a Python ``py_rollout``. Only the plant (MuJoCo, with its truth's force) and the
models' numpy paths (``DNN(backend="numpy")``, ``RBF.reference``) are shared with the package.
``stack.acceleration = "exact"`` (the oracle): each step's sample enters the stack one step
later, with the q̈ MuJoCo reported for its physics step."""

from __future__ import annotations

import dataclasses
import math
import types

import numpy as np

from lbcl_mj.laws import LINEARIZED, get_law
from lbcl_mj.network import DNN
from lbcl_mj.network.rbf import RBF
from lbcl_mj.sim import build


def desired(ref, t):
    """x_d, ẋ_d, ẍ_d of x_d,j = c_j + Σ_m A_jm sin(ω_jm t + φ_jm)."""
    A, w, p = (
        np.array(v, dtype=float).reshape(len(ref.amplitude), -1)
        for v in (ref.amplitude, ref.omega, ref.phase)
    )
    arg = w * t + p
    return (
        np.asarray(ref.offset) + (A * np.sin(arg)).sum(1),
        (A * w * np.cos(arg)).sum(1),
        -(A * w**2 * np.sin(arg)).sum(1),
    )


def dither(t):
    """d(t) of Sec. VI, as printed."""
    return (
        math.cos(0.2 * t) ** 2
        + math.sin(2 * t) ** 2 * math.cos(0.1 * t)
        + math.sin(-1.2 * t) ** 2 * math.cos(0.5 * t)
        + math.sin(t) ** 2
    )


def reference_loop(sc, law_name: str, theta0):
    """Run ``sc`` with ``law_name`` from ``theta0``; the record {q, u, delta_hat, theta}."""
    g, law = sc.gains, get_law(law_name)
    k = law.gains(dataclasses.asdict(g))  # β, γ1, γ2, γ3 as the law uses them
    with build(sc, law_name) as setup:
        plant, fast = setup.plant, setup.net
        if law.model == "regressor":  # Python already: Y(X) by Pinocchio or the drift's basis
            net = fast
        elif law.model == "rbf":  # the same features, its NumPy path, raw (no output scale)
            rbf = RBF(fast.centres, fast.halfwidth, fast.sigma, fast.n_out)
            net = types.SimpleNamespace(forward_jacobian=rbf.reference)
        else:
            net = DNN(
                fast.n_in,
                fast.widths,
                fast.n_out,
                sc.network.activation,
                backend="numpy",
                input_center=fast.in_center,
                input_halfwidth=1 / fast.in_scale,
            )  # Φ̃, raw
        s, n, rho = fast.out_scale, fast.n_out, fast.rho
        dt, K = sc.sim.control_dt, setup.steps
        bar, eps = sc.projection.theta_bar, sc.projection.epsilon_frac * sc.projection.theta_bar**2
        plant.reset(np.array(sc.initial.q), np.array(sc.initial.qd))
        theta, G_inv = np.array(theta0, dtype=float), np.eye(rho) / g.Gamma0
        Gamma = np.linalg.inv(G_inv)
        samples, stack, since = [], [], 0
        exact, last, qacc = sc.stack.acceleration == "exact", None, np.empty(n)
        rec = {key: [] for key in ("q", "u", "delta_hat", "theta")}
        for step in range(K):
            t = step * dt
            q, qd = plant.data.qpos.copy(), plant.data.qvel.copy()
            X = np.concatenate([q, qd])
            xd, xd_dot, xd_dd = desired(sc.reference, t)
            e, edot = q - xd, qd - xd_dot
            r = edot + g.alpha1 * e  # eqs. error, resError
            phi, jac = net.forward_jacobian(X[None], theta)
            u = xd_dd - s * phi[0] - g.k1 * r - e - g.alpha1 * edot  # eq. u
            M = plant.mass_matrix() if plant.input_map == "mass_matrix" else np.eye(n)
            tau = M @ u
            assert np.all(tau >= plant.tau_min) and np.all(tau <= plant.tau_max), "saturated"
            if step == 0:  # observer start (D3): r̂(t0) = r(t0), Δ̂(t0) = δ0
                r_hat, integral, r0_tilde, u0 = r.copy(), np.zeros(n), np.zeros(n), u.copy()
            r_tilde = r - r_hat
            delta = (
                sc.observer.delta0
                + g.k_delta * (r_tilde - r0_tilde)
                + (u - u0)
                + (g.k_delta * g.alpha2 + 1) * integral
            )  # acc_obs_update, E1 corrected
            bracket = jac[0].T @ (r / s) - k["gamma2"] * theta
            S = np.zeros((rho, rho))
            if stack and k["gamma1"] != 0:  # Σ_i Φ′ᵢᵀ ε_i, re-evaluated at θ̂ (D5)
                Xi, ui, di = (np.array([x[j] for x in stack]) for j in range(3))
                phi_i, jac_i = net.forward_jacobian(Xi, theta)
                pred = np.einsum("inr,r->in", jac_i, theta) if law.residual == LINEARIZED else phi_i
                resid = (ui - di) / s + pred  # Implementable_Update (2)
                bracket -= k["gamma1"] * np.einsum("inr,in->r", jac_i, resid)
                S = np.einsum("inr,ins->rs", jac_i, jac_i)
            v = Gamma @ bracket + k["gamma3"] * dither(t)  # dither inside proj, outside Γ (D2)
            P, grad = theta @ theta - bar**2, 2 * theta
            if P > 0 and grad @ v > 0:  # smooth projection (Krstić et al., App. E)
                v = v - min(1, P / eps) * (grad @ v) / (grad @ Gamma @ grad) * (Gamma @ grad)
            new = theta + dt * v
            radius = math.sqrt(bar**2 + eps)
            new *= min(1.0, radius / np.linalg.norm(new))  # back onto Π_ε
            cand = G_inv + dt * (-k["beta"] * G_inv + k["gamma1"] * S)  # eq. AdaptiveGamma
            lam = 1 / np.linalg.eigvalsh(cand)
            if lam.min() > g.Gamma_lambda_min and lam.max() < g.Gamma_lambda_max:
                G_inv = cand
                Gamma = np.linalg.inv(G_inv)
            for key, value in (("q", q), ("u", u), ("delta_hat", delta), ("theta", theta)):
                rec[key].append(value)
            theta = new
            r_hat = r_hat + dt * (delta - xd_dd + g.alpha1 * edot + g.alpha2 * r_tilde)
            integral = integral + dt * r_tilde  # r_obs_update, ∫r̃ by Euler (D4)
            sample = (X, u, delta) if not exact else last
            if sample is not None and (t if not exact else t - dt) >= sc.stack.t_delta - 1e-9:
                samples.append(sample)  # the sample (X, u, Δ̂) after t_Δ
                since += 1
                if since == sc.stack.refresh:
                    stack, since = samples[-sc.stack.window :], 0
            plant.apply(tau)
            plant.advance(setup.substeps, qacc)
            last = (X, u, qacc.copy())  # this step's sample with MuJoCo's q̈ (the oracle)
    return {key: np.array(v) for key, v in rec.items()}

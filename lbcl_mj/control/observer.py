"""Dynamic state-derivative observer (eqs. r_obs_update, acc_obs_update), erratum E1 corrected.

r̂ estimates r and Δ̂ estimates ẍ = f + u; r̃ = r − r̂, Δ̃ = ẍ − Δ̂.

    ṙ̂ = Δ̂ − ẍ_d + α1 ė + α2 r̃                                     (r_obs_update)
    Δ̂̇ = r̃ + k_Δ Δ̃ + u̇    (E1: the printed −u̇ is a sign error)       (acc_obs_update)

Since ṙ̃ = Δ̃ − α2 r̃, Δ̃ = ṙ̃ + α2 r̃, and integrating Δ̂̇ gives the implementable form

    Δ̂(t) = Δ̂(t0) + k_Δ(r̃(t) − r̃(t0)) + s·(u(t) − u(t0)) + (k_Δ α2 + 1) ∫_{t0}^{t} r̃ dτ,

with s = +1 (corrected, default) or s = −1 (as printed, kept as an option to show the error:
the error dynamics then read Δ̃̇ = ḟ + 2u̇ − r̃ − k_Δ Δ̃ instead of ḟ − r̃ − k_Δ Δ̃).
Discrete time (D4): r̂ and ∫r̃ are stepped by explicit Euler at the control rate.
"""

from __future__ import annotations

import math

import numpy as np

from lbcl_mj._jit import jit
from lbcl_mj.errors import ConfigError

Array = np.ndarray

INPUT_SIGNS = {"corrected": 1.0, "printed": -1.0}


def settling_time(
    k_delta: float, alpha2: float, delta_f: float, accuracy: float, z0_norm: float, t0: float = 0.0
) -> float:
    """t_Δ of Lemma ObserverLemma: the time after which ‖z‖ = ‖[Δ̃; r̃]‖ ≤ δ_Δ = ``accuracy``.

    With Λ1 = min(k_Δ, 2α2) and ‖ḟ‖ ≤ δ_f the lemma's proof gives
    ‖z(t)‖² ≤ ‖z(t0)‖² e^{−Λ1(t−t0)} + δ_f²/(k_Δ Λ1) (1 − e^{−Λ1(t−t0)}), hence
    t_Δ = t0 + (1/Λ1) ln((k_Δ Λ1 ‖z(t0)‖² − δ_f²) / (k_Δ Λ1 δ_Δ² − δ_f²)), feasible only if
    k_Δ Λ1 > δ_f²/δ_Δ² (else :class:`ConfigError`). A z(t0) already inside the bound gives t0.
    (The lemma's statement prints δ_f²/Λ1 in the bound; its proof, and t_Δ, use δ_f²/(k_Δ Λ1).)
    """
    if not (k_delta > 0 and alpha2 > 0 and accuracy > 0 and delta_f >= 0 and z0_norm >= 0):
        raise ConfigError("settling time: need k_Δ, α2, δ_Δ > 0 and δ_f, ‖z(t0)‖ ≥ 0")
    lam1 = min(k_delta, 2.0 * alpha2)
    if not k_delta * lam1 > delta_f**2 / accuracy**2:
        raise ConfigError(
            f"settling time infeasible: k_Δ Λ1 = {k_delta * lam1:g} must exceed δ_f²/δ_Δ² = "
            f"{delta_f**2 / accuracy**2:g} (raise k_Δ or α2, or ask for a coarser accuracy)"
        )
    num = k_delta * lam1 * z0_norm**2 - delta_f**2
    den = k_delta * lam1 * accuracy**2 - delta_f**2
    return t0 if num <= den else t0 + math.log(num / den) / lam1


R_HAT, INTEGRAL, R_TILDE0, U0, DELTA0 = range(5)  # rows of the observer state (5, n)


@jit
def observer_start(r: Array, u: Array, r_hat0_zero: bool, delta0: float) -> Array:
    """The state at t0 (D3 default: r̂(t0) = r(t0), Δ̂(t0) = 0): rows r̂ [rad/s], ∫r̃ [rad],
    r̃(t0) [rad/s], u(t0) [rad/s²], Δ̂(t0) [rad/s²]."""
    obs = np.zeros((5, r.shape[0]))
    if not r_hat0_zero:
        obs[R_HAT] = r
    obs[R_TILDE0] = r - obs[R_HAT]
    obs[U0] = u
    obs[DELTA0] = delta0
    return obs


@jit
def output_form(r, u, r_hat, integral, r_tilde0, u0, delta0, k_delta, alpha2, input_sign):
    """(r̃, Δ̂) at the current step from the implementable form (with the state's rows)."""
    r_tilde = r - r_hat
    delta_hat = (
        delta0
        + k_delta * (r_tilde - r_tilde0)
        + input_sign * (u - u0)
        + (k_delta * alpha2 + 1.0) * integral
    )
    return r_tilde, delta_hat


@jit
def advance_form(r_hat, integral, r_tilde, delta_hat, xdd_d, edot, alpha1, alpha2, dt):
    """Euler step of r̂ (eq. r_obs_update) and of ∫r̃ on arrays: (r̂, ∫r̃)."""
    r_hat_dot = delta_hat - xdd_d + alpha1 * edot + alpha2 * r_tilde
    return r_hat + dt * r_hat_dot, integral + dt * r_tilde

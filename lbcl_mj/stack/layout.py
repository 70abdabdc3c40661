"""Named layouts of the arrays that cross the compiled boundary — each defined once, used by name.

**The record** (one row per control step, ``sim/step.Record``): ``VEC`` per-joint signals
(K, len(VEC), n) and ``SCA`` scalars (K, len(SCA)); the index constants name the columns. The
true state (q, q̇, from MuJoCo) and the measured one (q_meas, q̇_meas: what the controller
read, ``sim/measure.py``) are kept apart: scoring uses the true state, the controller, the
observer and the stack only ever see the measured one. Likewise the commanded torque and u
(``tau``, ``u``) and what the motors applied (``tau_applied``, ``u_applied`` = M⁻¹ τ_applied,
``sim/actuate.py``) and the external disturbance torque (``tau_external``, ``sim/events.py``;
``u_applied`` = M⁻¹ (τ_applied + d)): the truth check uses what was applied.

**The stack sample** (one row of the history stack, ``stack/history.py``): [X | u | Δ̂ | Φ̃(X)] and,
when the stack is frozen (``stack.reevaluate = false``, D5 off), vec Φ̃′(X) after them. X is
the measured state, 2n numbers; u, Δ̂, Φ̃ n each; Φ̃′ n·ρ. The ``sample_*`` functions read
one field of a block of rows.
"""

from __future__ import annotations

import numpy as np

from lbcl_mj._jit import jit

Array = np.ndarray

# -- the record ---------------------------------------------------------------------------
VEC = (
    "q",
    "qd",
    "q_meas",
    "qd_meas",
    "x_d",
    "e",
    "u",
    "tau",
    "f_hat",
    "delta_hat",
    "r_tilde",
    "tau_applied",
    "u_applied",
    "tau_external",
)
(
    Q,
    QD,
    Q_MEAS,
    QD_MEAS,
    X_D,
    E,
    U,
    TAU,
    F_HAT,
    DELTA_HAT,
    R_TILDE,
    TAU_APPLIED,
    U_APPLIED,
    TAU_EXTERNAL,
) = range(len(VEC))
# units of every column (rad and rad/s for a hinge; m, m/s and N for a slide joint)
UNITS = {
    "q": "rad",
    "qd": "rad/s",
    "q_meas": "rad",
    "qd_meas": "rad/s",
    "x_d": "rad",
    "e": "rad",
    "u": "rad/s²",
    "tau": "N m",
    "f_hat": "rad/s²",
    "delta_hat": "rad/s²",
    "r_tilde": "rad/s",
    "tau_applied": "N m",
    "u_applied": "rad/s²",
    "tau_external": "N m",
    "t": "s",
    "stack_n": "samples",
    "stack_lambda_min": "-",
    "stack_rank": "-",
    "gamma_eig_min": "-",
    "gamma_eig_max": "-",
}
SCA = ("t", "stack_n", "stack_lambda_min", "stack_rank", "gamma_eig_min", "gamma_eig_max")
T, STACK_N, STACK_LAMBDA, STACK_RANK, GAMMA_MIN, GAMMA_MAX = range(len(SCA))


# -- the stack sample ---------------------------------------------------------------------
SAMPLE_FIELDS = 5  # X (2 blocks of n), u, Δ̂, Φ̃: 5n numbers before the optional vec Φ̃′


def sample_width(n: int, rho: int, reevaluate: bool) -> int:
    """Numbers in one stack sample of a plant of n joints and a network of ρ weights."""
    return SAMPLE_FIELDS * n + (0 if reevaluate else n * rho)


@jit
def sample_row(X: Array, u: Array, delta_hat: Array, phi: Array, jac: Array, reevaluate: bool):
    """The stack sample [X, u, Δ̂, Φ̃(X)] (+ vec Φ̃′(X) when D5 is off)."""
    row = np.concatenate((X, u, delta_hat, phi))
    return row if reevaluate else np.concatenate((row, jac.ravel()))


@jit
def sample_x(rows: Array, n: int) -> Array:
    """X_i of every row, (N, 2n)."""
    return np.ascontiguousarray(rows[:, : 2 * n])


@jit
def sample_u(rows: Array, n: int) -> Array:
    """u_i of every row, (N, n) (a view)."""
    return rows[:, 2 * n : 3 * n]


@jit
def sample_delta(rows: Array, n: int) -> Array:
    """Δ̂_i of every row, (N, n) (a view)."""
    return rows[:, 3 * n : 4 * n]


@jit
def sample_phi(rows: Array, n: int) -> Array:
    """Φ̃(X_i) stored with every row, (N, n)."""
    return np.ascontiguousarray(rows[:, 4 * n : 5 * n])


@jit
def sample_jac(rows: Array, n: int, rho: int) -> Array:
    """Φ̃′(X_i) stored with every row (frozen stack only), (N, n, ρ)."""
    return np.ascontiguousarray(rows[:, 5 * n :]).reshape(rows.shape[0], n, rho)

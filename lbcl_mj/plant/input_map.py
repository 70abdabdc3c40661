"""The input map: from the controller's u to the motors' τ, and back (eq. dynamics).

The theory needs ẍ = f + u. The paper plant has M = I, so τ = u; an arm has τ = M(q)·u with
M from MuJoCo at the control step's state. The joint torque is clipped to the motors' limits
(saturation is counted); the u the plant then really receives is M⁻¹ τ_clipped, and that u is
what the observer, the stack and the scoring see.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from lbcl_mj._jit import jit

Array = np.ndarray


class PlantIO(NamedTuple):
    """What the compiled control step reads and writes: views into MjData, and the map."""

    qpos: Array  # (n,) [rad]
    qvel: Array  # (n,) [rad/s]
    ctrl: Array  # (n_u,) motor commands
    M: Array  # (n, n) M(q) at this step (identity for the paper plant) [kg m²]
    tau_min: Array  # (n,) joint-torque limits [N m]
    tau_max: Array
    act_joint: Array  # (n_u,) joint of each actuator
    gear: Array  # (n_u,)
    external: Array  # (n,) external joint torque for the next physics steps [N m]
    warnings: Array  # MuJoCo's warning counters (a view), indexed by mjtWarning
    watched: Array  # int: the warnings that mean the physics diverged (DIVERGENCE_WARNINGS)


@jit
def input_map(M: Array, u_cmd: Array, tau_min: Array, tau_max: Array):
    """(τ applied [N m], u received [rad/s²], saturated?) for the commanded u."""
    tau_cmd = M @ u_cmd
    tau = np.minimum(np.maximum(tau_cmd, tau_min), tau_max)
    if np.all(tau == tau_cmd):
        return tau, u_cmd.copy(), False
    return tau, np.linalg.solve(M, tau), True


@jit
def write_ctrl(ctrl: Array, tau: Array, act_joint: Array, gear: Array) -> None:
    """MuJoCo's motor command for the joint torque τ: ctrl_a = τ_j(a) / gear_a."""
    for a in range(ctrl.shape[0]):
        ctrl[a] = tau[act_joint[a]] / gear[a]

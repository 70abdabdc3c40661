"""Why MuJoCo's physics step departs from the q̈ the truth describes (the integration rule).

The truth residual compares MuJoCo's q̈ with f + u at each control step, but MuJoCo's
integrators do not all advance q̇ by h·q̈: its Euler step (with ``eulerdamp``, the default) and
``implicitfast``/``implicit`` integrate joint damping implicitly, q̇ ← q̇ + h (M + h D)⁻¹(…),
which departs from h·q̈ by a share of order h·D/λmin(M) — large for a light link with a damped
joint and a coarse step. The truth is kept for the continuous dynamics ẍ = f + u; where the
step departs from it by more than the integration rule allows, the run is flagged and this
module's words say why and what fixes it.
"""

from __future__ import annotations

import mujoco
import numpy as np

Array = np.ndarray


def damping_ratio(model: mujoco.MjModel, q: Array) -> float:
    """max damping · h / λmin(M(q)) [-]: the implicit damping's share of a step at q."""
    data = mujoco.MjData(model)
    data.qpos[:] = q
    mujoco.mj_fwdPosition(model, data)
    M = np.zeros((model.nv, model.nv))
    mujoco.mj_fullM(model, data, M)
    lam = float(np.linalg.eigvalsh(0.5 * (M + M.T))[0])
    return float(np.max(model.dof_damping, initial=0.0)) * model.opt.timestep / max(lam, 1e-300)


def gap_cause(model: mujoco.MjModel, q: Array) -> str:
    """The cause of an integration gap at state q, and the fix, in one sentence."""
    I = mujoco.mjtIntegrator  # noqa: E741
    implicit_damping = model.opt.integrator in (I.mjINT_IMPLICITFAST, I.mjINT_IMPLICIT) or (
        model.opt.integrator == I.mjINT_EULER
        and not model.opt.disableflags & int(mujoco.mjtDisableBit.mjDSBL_EULERDAMP)
    )
    h = model.opt.timestep
    if implicit_damping and np.any(model.dof_damping > 0):
        ratio = damping_ratio(model, q)
        return (
            f"the physics step integrates joint damping implicitly: damping·dt / λmin(M) = "
            f"{ratio:.3g} at the worst state (dt = {h:g} s); fix: a smaller sim.physics_dt, "
            'sim.integrator = "RK4", or <flag eulerdamp="disable"/> in the model\'s <option> '
            "(the truth is kept for the continuous dynamics ẍ = f + u)"
        )
    return (
        f"the physics step's own error, O(dt·|d³q/dt³|) at dt = {h:g} s; fix: a smaller "
        "sim.physics_dt (the truth is kept for the continuous dynamics ẍ = f + u)"
    )

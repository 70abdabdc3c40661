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


RK4_LIMIT = 2.78  # [-] RK4's stability limit on the negative real axis: h·|λ| < 2.785
EXPLICIT_LIMIT = 2.0  # [-] explicit Euler's: h·|λ| < 2 (damping integrated explicitly)


def _damping_mode(model: mujoco.MjModel) -> str:
    """How the physics step integrates joint damping: "implicit" (implicitfast, implicit),
    "eulerdamp" (Euler, implicitly), "explicit" (Euler with eulerdamp disabled) or "rk4"."""
    I = mujoco.mjtIntegrator  # noqa: E741
    if model.opt.integrator in (I.mjINT_IMPLICITFAST, I.mjINT_IMPLICIT):
        return "implicit"
    if model.opt.integrator == I.mjINT_RK4:
        return "rk4"
    off = model.opt.disableflags & int(mujoco.mjtDisableBit.mjDSBL_EULERDAMP)
    return "explicit" if off else "eulerdamp"


def stable_step(limit: float, h: float, ratio: float) -> float:
    """[s] the step 20 % inside a stability limit on damping·dt/λmin(M), from its value at h."""
    return 0.8 * limit * h / ratio


def gap_cause(model: mujoco.MjModel, q: Array) -> str:
    """The cause of an integration gap at state q, and the fix that works for the integrator in
    use, in one sentence: under implicit damping the damping's share r = damping·dt/λmin(M);
    RK4 is stable for r below :data:`RK4_LIMIT` (so the step it needs is dt·RK4_LIMIT/r, with
    a margin), Euler without eulerdamp below :data:`EXPLICIT_LIMIT` — advice that would make
    the run diverge is not given."""
    mode, h = _damping_mode(model), model.opt.timestep
    implicit, eulerdamp = mode == "implicit", mode == "eulerdamp"
    keep = " (the truth is kept for the continuous dynamics ẍ = f + u)"
    if (implicit or eulerdamp) and np.any(model.dof_damping > 0):
        ratio = damping_ratio(model, q)
        rk4_dt = stable_step(RK4_LIMIT, h, ratio)
        fixes = ["a smaller sim.physics_dt"]
        if rk4_dt >= h:
            fixes.append('sim.integrator = "RK4" at this step')
        else:
            fixes.append(
                f'sim.integrator = "RK4" with sim.physics_dt ≤ {rk4_dt:.2g} s (at {h:g} s RK4 '
                f"diverges: damping·dt / λmin(M) = {ratio:.3g} > {RK4_LIMIT})"
            )
        if eulerdamp and ratio < 0.5 * EXPLICIT_LIMIT:  # explicit damping stays stable there
            fixes.append('<flag eulerdamp="disable"/> in the model\'s <option>')
        which = "implicitfast/implicit" if implicit else "Euler with eulerdamp"
        return (
            f"the physics step ({which}) integrates joint damping implicitly: damping·dt / "
            f"λmin(M) = {ratio:.3g} at the worst state (dt = {h:g} s); fix: "
            + ", or ".join(fixes)
            + keep
        )
    return (
        f"the physics step's own error, O(dt·|d³q/dt³|) at dt = {h:g} s; fix: a smaller "
        "sim.physics_dt" + keep
    )


EARLY = 10  # control steps: a divergence this soon is the physics step's, not the learning's


def early_divergence(model: mujoco.MjModel, q: Array) -> str:
    """Why a run that diverged within its first :data:`EARLY` control steps did, when the
    damping's share r = damping·dt/λmin(M) at its start says the physics step is unstable —
    RK4 beyond r ≈ 2.78, Euler without eulerdamp beyond 2 — and the fix; "" otherwise."""
    limit = {"rk4": RK4_LIMIT, "explicit": EXPLICIT_LIMIT}.get(_damping_mode(model))
    if limit is None or not np.any(model.dof_damping > 0):
        return ""
    ratio, h = damping_ratio(model, q), model.opt.timestep
    if ratio < limit:
        return ""
    stable = stable_step(limit, h, ratio)
    return (
        f"; the physics step is unstable for this arm: damping·dt / λmin(M) = {ratio:.3g} at "
        f"the start (dt = {h:g} s), above {limit} — fix: sim.physics_dt ≤ {stable:.2g} s, or "
        'sim.integrator = "implicitfast" (stable at any step, with an integration gap to check)'
    )

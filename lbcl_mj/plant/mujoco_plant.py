"""A MuJoCo model as the plant: u through its motors, zero-order hold, fine physics steps.

The controller runs at the control rate; between two control steps the motor command is held
(ZOH, decision D4) while MuJoCo integrates at its own, finer ``physics_dt``. An optional
generalized force (the paper's drift f, or the arm's smooth Coulomb friction −τ_c) acts at
every physics step, from the state at the start of that step: computed inside MuJoCo's step by
the native passive-force callback (:mod:`lbcl_mj.plant.native_force`) when the plant is given
its ``native`` description and numba is installed, else written into ``qfrc_applied`` from Python
before each physics step (the reference path; the two agree to round-off, tested).

Input map: the theory needs ẍ = f + u. The paper plant has M = I, so τ = u ("identity"); an
arm has τ = M(q)·u ("mass_matrix", M from ``mj_fullM`` at each control step). The torque is
clipped to the motors' ``ctrlrange``; the u the plant then really receives is M⁻¹ τ_clipped.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import mujoco
import numpy as np

from lbcl_mj.errors import ConfigError, ModelError
from lbcl_mj.plant import native_force

Array = np.ndarray
Force = Callable[[Array, Array], tuple[float, ...]]

INPUT_MAPS = ("identity", "mass_matrix")
DIVERGENCE_WARNINGS = ("mjWARN_BADQACC", "mjWARN_BADQPOS", "mjWARN_BADQVEL", "mjWARN_BADCTRL")


def load_model(path: str | Path) -> mujoco.MjModel:
    """Compile an MJCF file; raise :class:`ModelError` naming the file on failure."""
    path = Path(path)
    if not path.is_file():
        raise ModelError(f"{path}: model file not found")
    try:
        return mujoco.MjModel.from_xml_path(str(path))
    except ValueError as exc:
        raise ModelError(f"{path}: MuJoCo cannot compile it: {exc}") from None


def check_actuation(model: mujoco.MjModel, path: str | Path) -> None:
    """The theory needs one motor per joint with unit gear: τ_j = u_j."""
    if model.nu != model.nv or model.nq != model.nv:
        raise ModelError(
            f"{path}: expected one actuator per 1-DOF joint, got nq={model.nq}, "
            f"nv={model.nv}, nu={model.nu}"
        )
    for a in range(model.nu):
        name = mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_ACTUATOR, a) or f"#{a}"
        if model.actuator_trntype[a] != mujoco.mjtTrn.mjTRN_JOINT:
            raise ModelError(f"{path}: actuator '{name}' must drive a joint")
        if model.actuator_trnid[a, 0] != a or model.actuator_gear[a, 0] != 1.0:
            raise ModelError(f"{path}: actuator '{name}' must drive joint {a} with gear 1")
        if model.actuator_biastype[a] != 0 or model.actuator_gaintype[a] != 0:
            raise ModelError(f"{path}: actuator '{name}' must be a <motor>")


class MujocoPlant:
    """Stateful wrapper around ``MjModel``/``MjData`` for the simulation loop."""

    def __init__(
        self,
        path: str | Path,
        physics_dt: float,
        force: Force | None = None,
        input_map: str = "identity",
        native: native_force.NativeForce | None = None,
    ) -> None:
        if not physics_dt > 0:
            raise ConfigError(f"physics_dt must be > 0 s, got {physics_dt}")
        if input_map not in INPUT_MAPS:
            raise ConfigError(f"input_map must be one of {INPUT_MAPS}, got {input_map!r}")
        self.input_map = input_map
        self.path = Path(path)
        self.model = load_model(self.path)
        check_actuation(self.model, self.path)
        self.model.opt.timestep = physics_dt
        self.data = mujoco.MjData(self.model)
        self.force = force
        self._native = None
        if native is not None and force is not None and native_force.available():
            self._native = native_force.register(self.model, self.data, native)
        self.n = self.model.nv
        limited = self.model.actuator_ctrllimited.astype(bool)
        rng = self.model.actuator_ctrlrange
        self.u_min = np.where(limited, rng[:, 0], -np.inf)  # [N m]
        self.u_max = np.where(limited, rng[:, 1], np.inf)  # [N m]

    @property
    def native(self) -> bool:
        """True when the force is computed inside MuJoCo's step by the native callback."""
        return self._native is not None

    def close(self) -> None:
        """Release the native callback's slot (also done when the plant is collected)."""
        if self._native is not None:
            self._native.release()
            self._native = None

    def reset(self, q: Array, qd: Array) -> None:
        """Set the state (q [rad], q̇ [rad/s]) and clear warnings."""
        mujoco.mj_resetData(self.model, self.data)
        self.data.qpos[:] = q
        self.data.qvel[:] = qd
        mujoco.mj_forward(self.model, self.data)

    def state(self) -> tuple[Array, Array]:
        """Copies of (q, q̇)."""
        return self.data.qpos.copy(), self.data.qvel.copy()

    def mass_matrix(self) -> Array:
        """M(q) at the current state [kg m²] (position stage only; ``qacc`` runs the rest)."""
        mujoco.mj_fwdPosition(self.model, self.data)
        M = np.zeros((self.n, self.n))
        mujoco.mj_fullM(self.model, self.data, M)
        return M

    def torque(self, u_cmd: Array) -> tuple[Array, Array, bool]:
        """(τ applied, u the plant receives, whether a motor saturated) for a commanded u."""
        if self.input_map == "identity":
            tau = np.clip(u_cmd, self.u_min, self.u_max)
            return tau, tau, bool(np.any(tau != u_cmd))
        M = self.mass_matrix()
        tau_cmd = M @ u_cmd
        tau = np.clip(tau_cmd, self.u_min, self.u_max)
        if np.array_equal(tau, tau_cmd):
            return tau, u_cmd, False
        return tau, np.linalg.solve(M, tau), True

    def qacc(self, tau: Array) -> Array:
        """MuJoCo's q̈ (``qacc`` after ``mj_forward``) at the current state under τ."""
        m, d = self.model, self.data
        d.ctrl[:] = tau
        if self._native is None:
            d.qfrc_applied[:] = self.force(d.qpos, d.qvel) if self.force else 0.0
        mujoco.mj_forward(m, d)
        return d.qacc.copy()

    def body_poses(self) -> tuple[Array, Array]:
        """World positions [m] and quaternions (w, x, y, z) of every body, from the last forward."""
        return self.data.xpos.copy(), self.data.xquat.copy()

    def step(self, tau: Array, substeps: int) -> None:
        """Hold ``tau`` on the motors for ``substeps`` physics steps."""
        m, d = self.model, self.data
        d.ctrl[:] = tau
        if self.force is None or self._native is not None:
            mujoco.mj_step(m, d, nstep=substeps)
            return
        q, v, qfrc, force = d.qpos, d.qvel, d.qfrc_applied, self.force
        for _ in range(substeps):
            qfrc[:] = force(q, v)
            mujoco.mj_step(m, d)

    def divergence_warning(self) -> str | None:
        """Name of a MuJoCo divergence warning raised so far (MuJoCo resets on those)."""
        for name in DIVERGENCE_WARNINGS:
            if self.data.warning[getattr(mujoco.mjtWarning, name)].number > 0:
                return name
        return None

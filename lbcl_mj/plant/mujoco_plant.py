"""A MuJoCo model as the plant: u through its motors, zero-order hold, fine physics steps.

The controller runs at the control rate; between two control steps the motor command is held
(ZOH, decision D4) while MuJoCo integrates at its own, finer ``physics_dt``. An optional
generalized force (the paper's drift f, or the arm's smooth Coulomb friction −τ_c) acts at
every physics step, from the state at the start of that step: computed inside MuJoCo's step by
the native passive-force callback (:mod:`lbcl_mj.plant.native_force`), or — under
``LBCL_MJ_NO_JIT=1`` — written into ``qfrc_applied`` from Python before each physics step (the
reference path; the two agree to round-off, tested).

What the loop needs from the plant per control step: :meth:`prepare` (M(q) for the arm's input
map τ = M(q)·u), the views of :meth:`io` that the compiled step reads and writes, and
:meth:`advance`, which also hands back MuJoCo's q̈ at the control step's state under the held τ
(``qacc`` of the first physics step: MuJoCo's forward dynamics at that state, for Euler and the
implicit integrators; RK4 overwrites it, so there one ``mj_forward`` runs first).
"""

from __future__ import annotations

import copy
import hashlib
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import mujoco
import numpy as np

from lbcl_mj.errors import ConfigError, ModelError, one_line
from lbcl_mj.plant import native_force
from lbcl_mj.plant.friction import CoulombFriction, read_friction
from lbcl_mj.plant.input_map import PlantIO, write_ctrl
from lbcl_mj.plant.intake import INTEGRATORS, ArmInfo, inspect_arm
from lbcl_mj.plant.mjcf import flatten
from lbcl_mj.plant.payload import INERTIAL_FIELDS

Array = np.ndarray
Force = Callable[[Array, Array], tuple[float, ...]]

INPUT_MAPS = ("identity", "mass_matrix")
DIVERGENCE_WARNINGS = ("mjWARN_BADQACC", "mjWARN_BADQPOS", "mjWARN_BADQVEL", "mjWARN_BADCTRL")


_WARNINGS: list[str] = []  # MuJoCo's warning messages since the last take_warnings()


def _collect(message: str) -> None:
    if len(_WARNINGS) < 100:
        _WARNINGS.append(message)


if mujoco.get_mju_user_warning() is None:  # else someone else's handler: leave it
    mujoco.set_mju_user_warning(_collect)  # MuJoCo would write MUJOCO_LOG.TXT into the cwd


def take_warnings() -> list[str]:
    """MuJoCo's warnings since the last call (they go into the run's results, not a log file)."""
    out = _WARNINGS.copy()
    _WARNINGS.clear()
    return out


def load_model(path: str | Path) -> mujoco.MjModel:
    """Compile an MJCF file; raise :class:`ModelError` naming the file on failure."""
    path = Path(path)
    if not path.is_file():
        raise ModelError(f"{path}: model file not found")
    try:
        return mujoco.MjModel.from_xml_path(str(path))
    except ValueError as exc:
        raise ModelError(f"{path}: MuJoCo cannot compile it: {one_line(exc)}") from None


@dataclass(frozen=True)
class Compiled:
    """An MJCF file compiled and taken in: the model, what the intake found, its friction."""

    path: Path
    model: mujoco.MjModel  # shared: copy it before changing it (MujocoPlant does)
    info: ArmInfo
    friction: CoulombFriction | None


_COMPILED: dict[tuple[str, str], Compiled] = {}  # (resolved path, hash of its inlined text)
MEMO = 8  # models kept


def compile_model(path: str | Path) -> Compiled:
    """Compile ``path`` and run the model intake — once per process for the same file text
    (includes inlined: an edit of any of them compiles again), so loading a scenario and
    building its run compile the model once."""
    path = Path(path)
    try:
        key = (str(path.resolve()), hashlib.sha256(flatten(path).encode()).hexdigest())
    except ModelError:
        key = None  # not readable as XML: MuJoCo's compiler says why, below
    if key in _COMPILED:
        return _COMPILED[key]
    model = load_model(path)
    compiled = Compiled(path, model, inspect_arm(model, path), read_friction(model, path))
    if key is not None:
        if len(_COMPILED) >= MEMO:
            _COMPILED.pop(next(iter(_COMPILED)))
        _COMPILED[key] = compiled
    return compiled


class MujocoPlant:
    """Stateful wrapper around ``MjModel``/``MjData`` for the simulation loop."""

    def __init__(
        self,
        source: str | Path | Compiled,
        physics_dt: float | None = None,
        force: Force | None = None,
        input_map: str = "identity",
        native: native_force.NativeForce | None = None,
        integrator: str | None = None,
    ) -> None:
        if physics_dt is not None and not physics_dt > 0:
            raise ConfigError(f"physics_dt must be > 0 s, got {physics_dt}")
        if input_map not in INPUT_MAPS:
            raise ConfigError(f"input_map must be one of {INPUT_MAPS}, got {input_map!r}")
        if integrator is not None and integrator not in INTEGRATORS:
            raise ConfigError(
                f"integrator must be one of {sorted(INTEGRATORS)}, got {integrator!r}"
            )
        compiled = source if isinstance(source, Compiled) else compile_model(source)
        self.input_map = input_map
        self.path = compiled.path
        self.model = copy.copy(compiled.model)  # the physics step and integrator change below
        self.info = compiled.info
        if physics_dt is not None:  # else the file's own timestep
            self.model.opt.timestep = physics_dt
        if integrator is not None:
            self.model.opt.integrator = INTEGRATORS[integrator]
        self.data = mujoco.MjData(self.model)
        self.force = force
        self._native = None
        if native is not None and force is not None and native_force.available():
            self._native = native_force.register(self.model, self.data, native)
        self.n = self.model.nv
        self.tau_min, self.tau_max = self.info.tau_min, self.info.tau_max  # [N m]
        self.M = np.eye(self.n)  # M(q) [kg m²]; stays I for the identity map
        self.external = np.zeros(self.n)  # an external joint torque (sim/events.py) [N m]
        self._inertia0 = {k: getattr(self.model, k).copy() for k in INERTIAL_FIELDS}
        self._act_joint, self._gear = self.info.act_joint, self.info.gear
        self._rk4 = self.model.opt.integrator == mujoco.mjtIntegrator.mjINT_RK4
        self.watched = np.array([int(getattr(mujoco.mjtWarning, w)) for w in DIVERGENCE_WARNINGS])

    @property
    def first_order(self) -> bool:
        """Whether the integrator advances q̇ by h·q̈ (Euler, implicit, implicitfast) — the
        integration rule's premise — rather than by RK4's average of stages."""
        return not self._rk4

    @property
    def native(self) -> bool:
        """True when the force is computed inside MuJoCo's step by the native callback."""
        return self._native is not None

    def close(self) -> None:
        """Release the native callback's slot (also done when the plant is collected)."""
        if self._native is not None:
            self._native.release()
            self._native = None

    def __enter__(self) -> MujocoPlant:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def reset(self, q: Array, qd: Array) -> None:
        """Set the state (q [rad], q̇ [rad/s]), clear warnings, the external torque and any
        payload loaded."""
        self.load_inertia(self._inertia0)
        self.external[:] = 0.0
        mujoco.mj_resetData(self.model, self.data)
        self.data.qpos[:] = q
        self.data.qvel[:] = qd
        mujoco.mj_forward(self.model, self.data)

    def state(self) -> tuple[Array, Array]:
        """Copies of (q, q̇)."""
        return self.data.qpos.copy(), self.data.qvel.copy()

    def io(self) -> PlantIO:
        """The arrays the compiled control step reads and writes (views into MjData)."""
        d = self.data
        return PlantIO(
            d.qpos,
            d.qvel,
            d.ctrl,
            self.M,
            self.tau_min,
            self.tau_max,
            self._act_joint,
            self._gear,
            self.external,
            self.warnings(),
            self.watched,
        )

    def load_inertia(self, model: mujoco.MjModel | dict[str, Array]) -> None:
        """Take the bodies' inertial fields of ``model`` (the same arm, loaded: a payload,
        plant/payload.py; or a dict of those fields) from now on."""
        for name in INERTIAL_FIELDS:
            src = model[name] if isinstance(model, dict) else getattr(model, name)
            getattr(self.model, name)[:] = src

    def warnings(self) -> Array:
        """MuJoCo's warning counters (a view), indexed by ``mjtWarning``."""
        return self.data.warning.number

    def prepare(self) -> None:
        """Before a control step: M(q) into ``self.M`` for the arm's input map."""
        if self.input_map == "mass_matrix":
            self._mass_matrix(self.M)

    def mass_matrix(self) -> Array:
        """M(q) at the current state [kg m²] (a new array)."""
        return self._mass_matrix(np.zeros((self.n, self.n)))

    def _mass_matrix(self, out: Array) -> Array:
        mujoco.mj_fwdPosition(self.model, self.data)  # the position stage is all M needs
        mujoco.mj_fullM(self.model, self.data, out)
        return out

    def apply(self, tau: Array) -> None:
        """Command the joint torque τ [N m] through the motors."""
        write_ctrl(self.data.ctrl, np.asarray(tau, dtype=float), self._act_joint, self._gear)

    def qacc(self, tau: Array) -> Array:
        """MuJoCo's q̈ (``qacc`` after ``mj_forward``) at the current state under τ."""
        self.apply(tau)
        self._set_force()
        mujoco.mj_forward(self.model, self.data)
        return self.data.qacc.copy()

    def advance(self, substeps: int, qacc_out: Array, qvel_out: Array | None = None) -> None:
        """Hold the commanded τ for ``substeps`` physics steps; write MuJoCo's q̈ at the
        starting state into ``qacc_out`` and, if given, q̇ after the first physics step into
        ``qvel_out`` (the integration check: (q̇₁ − q̇₀)/dt against q̈)."""
        m, d = self.model, self.data
        if self._rk4:  # RK4's stages overwrite qacc: take it from a forward pass first
            self._set_force()
            mujoco.mj_forward(m, d)
            qacc_out[:] = d.qacc
        if self.force is not None and self._native is None:
            self._advance_reference(substeps, qacc_out, qvel_out)
            return
        d.qfrc_applied[:] = self.external
        mujoco.mj_step(m, d, nstep=1)
        if not self._rk4:
            qacc_out[:] = d.qacc
        if qvel_out is not None:
            qvel_out[:] = d.qvel
        if substeps > 1:
            mujoco.mj_step(m, d, nstep=substeps - 1)

    def _advance_reference(
        self, substeps: int, qacc_out: Array, qvel_out: Array | None = None
    ) -> None:
        """The same, with the force written into ``qfrc_applied`` from Python each step."""
        for i in range(substeps):
            self._set_force()
            mujoco.mj_step(self.model, self.data)
            if i == 0 and not self._rk4:
                qacc_out[:] = self.data.qacc
            if i == 0 and qvel_out is not None:
                qvel_out[:] = self.data.qvel

    def _set_force(self) -> None:
        d = self.data
        if self._native is None and self.force is not None:
            d.qfrc_applied[:] = np.add(self.force(d.qpos, d.qvel), self.external)
        else:
            d.qfrc_applied[:] = self.external

    def step(self, tau: Array, substeps: int) -> None:
        """Hold ``tau`` on the motors for ``substeps`` physics steps (tests and checks)."""
        self.apply(tau)
        self.advance(substeps, np.empty(self.n))

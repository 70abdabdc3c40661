"""State-dependent generalized forces inside MuJoCo's step: a native ``mjcb_passive`` callback.

The paper's drift f(q, q̇) and the arm's smooth Coulomb friction −τ_c(q̇) must be evaluated at
every physics step (10 per control step). Written from Python that is one interpreter round
trip per physics step; here one numba ``cfunc`` is MuJoCo's passive-force
callback, so ``mj_step(m, d, nstep)`` runs a whole control period in C. MuJoCo calls it at the
end of ``mj_passive`` (in every ``mj_step`` and ``mj_forward``); it adds the force to
``qfrc_passive``. The formulas are the very functions of ``paper_dynamics`` and ``friction``,
compiled — their one home stays there.

``mjcb_passive`` is global to the process, so the callback keeps a registry: a fixed table
with one slot per registered ``MjData`` — the address of the ``mjData`` struct, of its
``qpos``, ``qvel`` and ``qfrc_passive``, the force kind and its parameters. An ``MjData``
without a slot gets nothing from the callback. :func:`register` returns a handle whose
``release()`` (or garbage collection of the plant) frees the slot. The cfunc reads the
table's addresses through symbols this process registers (``pointers.register_address``), so
it is compiled once and cached like the rest (compiled per process it cost every command's start).

Hardening: installing refuses to replace a passive callback that someone else set (a clear
:class:`~lbcl_mj.errors.NativeCallbackError`, never a silent skip); and the first install in a
process runs a self-check — MuJoCo's q̈ with the callback against q̈ with the same force written
into ``qfrc_applied`` (MuJoCo's own path), for a drift and for the friction — and fails loudly
if they differ by more than :data:`SELF_CHECK_TOL` (a MuJoCo release that changed when or how
``mjcb_passive`` is called would show up here, not as silently wrong physics).
"""

from __future__ import annotations

import threading
import weakref
from dataclasses import dataclass

import mujoco
import numba
import numpy as np
from numba import types

from lbcl_mj._jit import ENABLED
from lbcl_mj.errors import ConfigError, NativeCallbackError
from lbcl_mj.plant.friction import coulomb_torque
from lbcl_mj.plant.paper_dynamics import DRIFT_IDS, DRIFTS, drift_by_id
from lbcl_mj.plant.pointers import address, f64_at, i64_at, register_address, registered

KINDS = {**DRIFT_IDS, "coulomb": len(DRIFT_IDS)}  # force kind → id in the callback's table
COULOMB = KINDS["coulomb"]
SLOTS = 64  # registered MjData at once
NPARAM = 16  # parameters per slot
_COLS = 6  # d, qpos, qvel, qfrc_passive, kind, nv
_TABLE = np.zeros((SLOTS, _COLS), dtype=np.int64)
_PARAMS = np.zeros((SLOTS, NPARAM), dtype=np.float64)
_LOCK = threading.Lock()
_CALLBACK = None
_CHECKED = False
SELF_CHECK_TOL = 1e-12  # native vs qfrc_applied q̈ [rad/s²]
_CHECK_XML = """<mujoco><option gravity="0 0 0"/><worldbody><body>
  <inertial pos="0 0 0" mass="1" diaginertia="0.3 0.4 0.5"/><joint name="a" axis="0 0 1"/>
  <body pos="0.2 0 0"><inertial pos="0.1 0 0" mass="0.5" diaginertia="0.01 0.02 0.02"/>
  <joint name="b" axis="0 0 1"/></body></body></worldbody>
  <actuator><motor joint="a"/><motor joint="b"/></actuator></mujoco>"""


@dataclass(frozen=True)
class NativeForce:
    """A force the callback can compute: ``kind`` (see KINDS) and its parameters.

    ``coulomb``: params = (v_s [rad/s], F_c,1 … F_c,n [N m]); the force is −F_c tanh(q̇/v_s).
    ``f1``, ``f2``, ``zero``: no parameters; the force is f(q, q̇) of Sec. VI.
    """

    kind: str
    params: tuple[float, ...] = ()


def available() -> bool:
    """True unless ``LBCL_MJ_NO_JIT=1``: then the interpreted reference path writes the force
    from Python."""
    return ENABLED


register_address("lbcl_mj_native_table", _TABLE.ctypes.data)
register_address("lbcl_mj_native_params", _PARAMS.ctypes.data)
_table_at = registered("lbcl_mj_native_table")
_params_at = registered("lbcl_mj_native_params")


_coulomb = numba.njit(inline="always")(coulomb_torque)


def _build_callback():
    """The callback as a C function (compiled on first use, then loaded from numba's cache:
    it reads only module globals, no closure, so its cache entry is the same in every
    process)."""

    @numba.cfunc(types.void(types.voidptr, types.voidptr), nopython=True, cache=True)
    def passive(m, d):  # pragma: no cover - runs inside MuJoCo, compiled
        table = numba.carray(i64_at(_table_at()), (SLOTS, _COLS))
        params = numba.carray(f64_at(_params_at()), (SLOTS, NPARAM))
        me = address(d)
        for s in range(SLOTS):
            if table[s, 0] != me:
                continue
            nv, kind = table[s, 5], table[s, 4]
            q = numba.carray(f64_at(table[s, 1]), (nv,))
            v = numba.carray(f64_at(table[s, 2]), (nv,))
            out = numba.carray(f64_at(table[s, 3]), (nv,))
            if kind == COULOMB:
                for j in range(nv):
                    out[j] -= _coulomb(params[s, 1 + j], v[j], params[s, 0])
            else:
                a, b = drift_by_id(kind, q[0], q[1], v[0], v[1])
                out[0] += a
                out[1] += b
            return

    return passive


def _install() -> None:
    """Install the callback (once per process) and self-check it; refuse a foreign one."""
    global _CALLBACK, _CHECKED
    if _CALLBACK is None:
        _CALLBACK = _build_callback()
    current = mujoco.get_mjcb_passive()
    if current is None:
        mujoco.set_mjcb_passive(_CALLBACK.ctypes)
    elif current is not _CALLBACK.ctypes:
        raise NativeCallbackError(
            f"MuJoCo's passive-force callback (mjcb_passive) is already set to {current!r}; "
            "lbcl-mj needs it for the drift and friction forces. Clear it with "
            "mujoco.set_mjcb_passive(None), or run with LBCL_MJ_NO_JIT=1 (forces from Python)"
        )
    if not _CHECKED:
        _CHECKED = True
        _self_check()


def _self_check() -> None:
    """q̈ with the callback = q̈ with the force in qfrc_applied, or a loud error."""
    model = mujoco.MjModel.from_xml_string(_CHECK_XML)
    rng = np.random.default_rng(0)
    F_c, v_s = np.array([0.3, 0.2]), 0.05
    cases = {
        "f1": lambda q, v: np.array(DRIFTS["f1"](*q, *v)),
        "coulomb": lambda q, v: -F_c * np.tanh(v / v_s),
    }
    worst = 0.0
    for kind, force in cases.items():
        native, plain = mujoco.MjData(model), mujoco.MjData(model)
        slot = _claim(model, native, NativeForce(kind, (v_s, *F_c) if kind == "coulomb" else ()))
        try:
            for _ in range(5):
                q, v, u = (rng.uniform(-1.0, 1.0, 2) for _ in range(3))
                for d in (native, plain):
                    d.qpos[:], d.qvel[:], d.ctrl[:] = q, v, u
                plain.qfrc_applied[:] = force(q, v)
                mujoco.mj_forward(model, native)
                mujoco.mj_forward(model, plain)
                worst = max(worst, float(np.max(np.abs(native.qacc - plain.qacc))))
        finally:
            _free(slot)
    if not worst <= SELF_CHECK_TOL:
        raise NativeCallbackError(
            f"self-check failed: the native passive-force callback changes q̈ by {worst:.3g} "
            f"rad/s² against MuJoCo's own qfrc_applied path (mujoco {mujoco.__version__}); "
            "this MuJoCo release calls mjcb_passive differently. Use a mujoco version inside "
            "the range pyproject.toml states, or run with LBCL_MJ_NO_JIT=1"
        )


class Registration:
    """A slot in the callback's table; ``release()`` frees it (idempotent)."""

    def __init__(self, slot: int, data: mujoco.MjData) -> None:
        self.slot = slot
        self._finalizer = weakref.finalize(data, _free, slot)

    def release(self) -> None:
        self._finalizer()


def _free(slot: int) -> None:
    with _LOCK:
        _TABLE[slot] = 0
        _PARAMS[slot] = 0.0


def _claim(model: mujoco.MjModel, data: mujoco.MjData, force: NativeForce) -> int:
    """Fill a free slot of the table for ``data``; return its index."""
    if force.kind not in KINDS:
        raise ConfigError(f"native force kind must be one of {sorted(KINDS)}, got {force.kind!r}")
    if force.kind in ("f1", "f2") and model.nv != 2:
        raise ConfigError(f"native force {force.kind!r} needs nv = 2, got {model.nv}")
    if len(force.params) > NPARAM:
        raise ConfigError(f"native force: at most {NPARAM} parameters, got {len(force.params)}")
    with _LOCK:
        free = np.flatnonzero(_TABLE[:, 0] == 0)
        if not len(free):
            raise NativeCallbackError(
                f"native force: all {SLOTS} slots are in use (more than {SLOTS} plants open in "
                "one process; close the ones you are done with)"
            )
        s = int(free[0])
        _PARAMS[s, : len(force.params)] = force.params
        _TABLE[s, 1:] = (
            data.qpos.ctypes.data,
            data.qvel.ctypes.data,
            data.qfrc_passive.ctypes.data,
            KINDS[force.kind],
            model.nv,
        )
        _TABLE[s, 0] = data._address  # last: the slot goes live only when complete
    return s


def register(model: mujoco.MjModel, data: mujoco.MjData, force: NativeForce) -> Registration:
    """Make the callback add ``force`` to ``data``'s passive force at every physics step."""
    _install()
    return Registration(_claim(model, data, force), data)

"""State-dependent generalized forces inside MuJoCo's step: a native ``mjcb_passive`` callback.

The paper's drift f(q, q̇) and the arm's smooth Coulomb friction −τ_c(q̇) must be evaluated at
every physics step (10 per control step). Written from Python that is one interpreter round
trip per physics step (≈ 3 µs each); here one numba ``cfunc`` is MuJoCo's passive-force
callback, so ``mj_step(m, d, nstep)`` runs a whole control period in C. MuJoCo calls it at the
end of ``mj_passive`` (in every ``mj_step`` and ``mj_forward``); it adds the force to
``qfrc_passive``. The formulas are the very functions of ``paper_dynamics`` and ``friction``,
compiled — their one home stays there.

``mjcb_passive`` is global to the process, so the callback keeps a registry: a fixed table
(its address compiled in) with one slot per registered ``MjData`` — the address of the
``mjData`` struct, of its ``qpos``, ``qvel`` and ``qfrc_passive``, the force kind and its
parameters. An ``MjData`` without a slot gets nothing from the callback. :func:`register`
returns a handle whose ``release()`` (or garbage collection of the plant) frees the slot.
The cfunc is compiled once per process, on first use (≈ 1 s; not cached, because the table
address is part of it).
"""

from __future__ import annotations

import threading
import weakref
from dataclasses import dataclass

import mujoco
import numpy as np

from lbcl_mj._jit import ENABLED

try:
    import numba
    from numba import types

    from lbcl_mj.plant.pointers import address, f64_at, i64_at
except ImportError:  # pragma: no cover - exercised only where numba is absent
    numba = None

COULOMB = 3  # kind id of the friction; 0–2 are paper_dynamics.DRIFT_IDS
SLOTS = 64  # registered MjData at once
NPARAM = 16  # parameters per slot
_COLS = 6  # d, qpos, qvel, qfrc_passive, kind, nv
_TABLE = np.zeros((SLOTS, _COLS), dtype=np.int64)
_PARAMS = np.zeros((SLOTS, NPARAM), dtype=np.float64)
_LOCK = threading.Lock()
_CALLBACK = None


@dataclass(frozen=True)
class NativeForce:
    """A force the callback can compute: ``kind`` (see KINDS) and its parameters.

    ``coulomb``: params = (v_s [rad/s], F_c,1 … F_c,n [N m]); the force is −F_c tanh(q̇/v_s).
    ``f1``, ``f2``, ``zero``: no parameters; the force is f(q, q̇) of Sec. VI.
    """

    kind: str
    params: tuple[float, ...] = ()


def available() -> bool:
    """True when numba can build the callback (not with ``LBCL_MJ_NO_JIT=1``: then the
    interpreted reference path writes the force from Python)."""
    return numba is not None and ENABLED


def _build_callback():
    from lbcl_mj.plant.friction import coulomb_torque
    from lbcl_mj.plant.paper_dynamics import drift_by_id

    _coulomb = numba.njit(inline="always")(coulomb_torque)
    table_at, params_at = _TABLE.ctypes.data, _PARAMS.ctypes.data

    @numba.cfunc(types.void(types.voidptr, types.voidptr), nopython=True)
    def passive(m, d):  # pragma: no cover - runs inside MuJoCo, compiled
        table = numba.carray(i64_at(table_at), (SLOTS, _COLS))
        params = numba.carray(f64_at(params_at), (SLOTS, NPARAM))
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
    global _CALLBACK
    if _CALLBACK is None:
        _CALLBACK = _build_callback()
    if mujoco.get_mjcb_passive() is None:
        mujoco.set_mjcb_passive(_CALLBACK.ctypes)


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


def register(model: mujoco.MjModel, data: mujoco.MjData, force: NativeForce) -> Registration:
    """Make the callback add ``force`` to ``data``'s passive force at every physics step."""
    from lbcl_mj.plant.paper_dynamics import DRIFT_IDS

    kinds = {**DRIFT_IDS, "coulomb": COULOMB}
    if force.kind not in kinds:
        raise ValueError(f"native force kind must be one of {sorted(kinds)}, got {force.kind!r}")
    if force.kind in ("f1", "f2") and model.nv != 2:
        raise ValueError(f"native force {force.kind!r} needs nv = 2, got {model.nv}")
    if len(force.params) > NPARAM:
        raise ValueError(f"native force: at most {NPARAM} parameters, got {len(force.params)}")
    _install()
    with _LOCK:
        free = np.flatnonzero(_TABLE[:, 0] == 0)
        if not len(free):
            raise RuntimeError(f"native force: all {SLOTS} slots are in use")
        s = int(free[0])
        _PARAMS[s, : len(force.params)] = force.params
        _TABLE[s, 1:] = (data.qpos.ctypes.data, data.qvel.ctypes.data,
                         data.qfrc_passive.ctypes.data, kinds[force.kind], model.nv)  # fmt: skip
        _TABLE[s, 0] = data._address  # last: the slot goes live only when complete
    return Registration(s, data)

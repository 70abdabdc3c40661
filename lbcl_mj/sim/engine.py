"""The compiled simulation loop: :mod:`lbcl_mj.sim.loop`'s control step, run by numba.

Every equation is the function of its home module (controller, observer, laws, gain,
projection, network kernel, drift, metrics), compiled; this module only threads the state
through, in the order of ``loop._control_step``. MuJoCo stays the plant: ``mj_step`` and
``mj_forward`` are called from compiled code through their C addresses, and the drift acts
inside MuJoCo's step by the native passive callback. Used for the paper plant (identity input
map, analytic truth) when numba is installed and ``sim.engine`` is "auto" or "compiled"; the
arm (Pinocchio truth, M(q) input map) runs the Python loop. The two loops agree to round-off
(``tests/test_engine.py``).

Runs in chunks of :data:`CHUNK` control steps, so Ctrl-C is answered between chunks (the
steps done are kept), and ``step_wall`` holds each chunk's wall time per step.
"""

from __future__ import annotations

import time

import mujoco
import numpy as np

from lbcl_mj._jit import ENABLED
from lbcl_mj.laws.gain import initial_gain
from lbcl_mj.plant.mujoco_plant import DIVERGENCE_WARNINGS
from lbcl_mj.plant.paper_dynamics import DRIFT_IDS
from lbcl_mj.plant.pointers import mujoco_function
from lbcl_mj.sim.compiled_step import (
    C_K,
    C_SAT,
    SCA,
    VEC,
    Params,
    Ptrs,
    Series,
    Stack,
)
from lbcl_mj.sim.compiled_step import run_steps as _run

CHUNK = 1000  # control steps per compiled call
NONFINITE_U = "non-finite control input"  # divergence reasons, shared with sim/loop.py
NONFINITE_X = "non-finite state or weights"


def max_state_reason(max_state: float) -> str:
    return f"‖X‖ exceeded sim.max_state = {max_state}"


def available(setup) -> bool:
    """True when this run can use the compiled loop."""
    sc = setup.scenario
    return (
        ENABLED
        and sc.sim.engine != "python"
        and sc.plant.kind == "paper"
        and setup.plant.native
        and setup.net.backend == "numba"
        and mujoco_function("mj_step") != 0
    )


def _params(setup) -> Params:
    sc, g = setup.scenario, setup.scenario.gains
    return Params(
        sc.sim.control_dt, g.alpha1, g.alpha2, g.k1, g.k_delta, g.beta, setup.gamma1,
        setup.gamma2, g.gamma3, sc.gain.lambda_min, sc.gain.lambda_max,
        sc.projection.theta_bar, setup.eps, setup.observer.input_sign, sc.sim.max_state,
        sc.stack.t_delta, sc.observer.delta0, setup.law.prediction == "linearized",
        sc.stack.reevaluate, sc.dither.placement, setup.substeps, sc.stack.refresh,
        sc.metrics.monitor_every, sc.metrics.rank_rtol, sc.observer.r_hat0 != "r0",
        DRIFT_IDS[sc.plant.drift], setup.net._act_id,
    )  # fmt: skip


def _ptrs(plant) -> Ptrs:
    m, d = plant.model, plant.data
    base, stride = d.warning.number.ctypes.data, d.warning.number.strides[0]
    warn = np.array(
        [base + stride * int(getattr(mujoco.mjtWarning, w)) for w in DIVERGENCE_WARNINGS]
    )
    return Ptrs(m._address, d._address, d.qpos.ctypes.data, d.qvel.ctypes.data,
                d.ctrl.ctypes.data, d.qacc.ctypes.data, d.xpos.ctypes.data,
                d.xquat.ctypes.data, warn, mujoco_function("mj_step"),
                mujoco_function("mj_forward"), m.nbody)  # fmt: skip


def _stack(setup) -> Stack:
    W, net = setup.scenario.stack.window, setup.net
    shapes = ((W, net.n_in), (W, net.n_out), (W, net.n_out), (W, net.n_out),
              (W, net.n_out, net.rho))  # fmt: skip
    return Stack(*(np.zeros(s) for s in shapes), *(np.zeros(s) for s in shapes))


def _series(setup) -> Series:
    K, n, nb = setup.steps, setup.net.n_out, setup.plant.model.nbody
    layers = len(setup.net.shapes)
    return Series(np.full((K, len(VEC), n), np.nan), np.full((K, len(SCA)), np.nan),
                  np.full((K, layers), np.nan), np.full((K, nb, 3), np.nan),
                  np.full((K, nb, 4), np.nan))  # fmt: skip


def _unpack(out: Series, wall: np.ndarray) -> dict[str, np.ndarray]:
    s = {name: out.vec[:, i].copy() for i, name in enumerate(VEC)}
    s.update({name: out.sca[:, i].copy() for i, name in enumerate(SCA)})
    s.update(step_wall=wall, theta_layer_norm=out.layer, body_pos=out.bpos, body_quat=out.bquat)
    return s


def _reason(setup, status: int) -> str | None:
    if status == 0:
        return None
    if status == 3:
        return max_state_reason(setup.scenario.sim.max_state)
    return {1: NONFINITE_U, 2: NONFINITE_X}.get(status) or DIVERGENCE_WARNINGS[status - 10]


def simulate_compiled(setup, theta0: np.ndarray, finish):
    """Run like :func:`lbcl_mj.sim.loop.simulate`; ``finish`` builds the RunResult."""
    sc, net, plant = setup.scenario, setup.net, setup.plant
    plant.reset(np.array(sc.initial.q), np.array(sc.initial.qd))
    theta = np.array(theta0, dtype=float)
    gain = initial_gain(net.rho, sc.gain.gamma0)  # arrays changed in place by the kernels
    Gamma, Gamma_inv, bounds = gain.Gamma, gain.Gamma_inv, gain.bounds.copy()
    obs, c, out = np.zeros((5, net.n_out)), np.zeros(8, dtype=np.int64), _series(setup)
    st, wall = _stack(setup), np.full(setup.steps, np.nan)
    args = (_params(setup), (net._rows, net._cols, net._offs), _ref(setup), _ptrs(plant),
            np.stack([plant.u_min, plant.u_max]), (setup.X_ot, setup.f_ot), theta, Gamma,
            Gamma_inv, bounds, obs, st, c, out)  # fmt: skip
    status, interrupted, t_run = 0, False, time.perf_counter()
    try:
        for k0 in range(0, setup.steps, CHUNK):
            t0 = time.perf_counter()
            status = _run(k0, min(k0 + CHUNK, setup.steps), *args)
            wall[k0 : c[C_K]] = (time.perf_counter() - t0) / max(c[C_K] - k0, 1)
            if status:
                break
    except KeyboardInterrupt:
        interrupted = True
    series = _unpack(out, wall)
    return finish(series, int(c[C_K]), theta, int(c[C_SAT]), _reason(setup, status),
                  interrupted, time.perf_counter() - t_run)  # fmt: skip


def _ref(setup):
    ref = setup.reference
    return (ref.amplitude, ref.omega, ref.phase, ref.offset)

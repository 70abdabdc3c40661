"""Does the ground truth describe the plant? Pinocchio's f + u against MuJoCo's q̈.

Two checks on an arm MJCF, each returning the largest residual max_j |q̈_MuJoCo − (f + u)|_j
[rad/s²], the state where it occurs, and why (:func:`diagnose`):

- random states inside the joint ranges (±π rad or ±1 m where a joint is unlimited) and the
  velocity box |q̇| ≤ ``qd_max``, random u with |u| ≤ ``u_max``, τ = M(q)u clipped to the motors;
- the states along a short closed-loop run (the check-truth study, ``studies/check_truth.py``).

The diagnosis splits MuJoCo's q̈ into its terms — M(q), the bias C q̇ + g, the passive force,
the actuator force, the constraint forces — and names every one that differs from the truth's,
and every constraint that acts (a joint limit, a contact, dry friction), largest first.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import mujoco
import numpy as np
import pinocchio as pin

from lbcl_mj.plant.input_map import input_map
from lbcl_mj.plant.intake import name_of
from lbcl_mj.plant.kinds import open_plant
from lbcl_mj.plant.mujoco_plant import MujocoPlant
from lbcl_mj.plant.truth import ArmTruth, sample_states

Array = np.ndarray
_CNSTR = mujoco.mjtConstraint


@dataclass(frozen=True)
class TruthCheck:
    """The worst residual of a check, where it occurred, and why."""

    residual: float  # [rad/s²]
    q: Array
    qd: Array
    u: Array
    reasons: tuple[str, ...]
    qacc: float = 0.0  # max_j |q̈_j| at that state [rad/s²]
    cond: float = 1.0  # cond(M(q)) there [-]

    @property
    def relative(self) -> float:
        """The residual over max(1, |q̈|): what the truth rule compares with its tolerance."""
        return self.residual / max(1.0, self.qacc)


def diagnose(truth: ArmTruth, plant: MujocoPlant, tau: Array, tol: float = 1e-9) -> tuple[str, ...]:
    """Why MuJoCo's q̈ at the plant's current state under joint torque ``tau`` (applied)
    differs from f + u."""
    m, d, n = plant.model, plant.data, plant.n
    q, qd = d.qpos.copy(), d.qvel.copy()
    mujoco.mj_forward(m, d)
    M = np.zeros((n, n))
    mujoco.mj_fullM(m, d, M)
    Mp = pin.crba(truth.model, truth.data, q)
    Mp = np.triu(Mp) + np.triu(Mp, 1).T
    terms = (
        ("inertia M(q)", M - Mp),
        (
            "bias C(q, q̇)q̇ + g(q)",
            d.qfrc_bias - pin.rnea(truth.model, truth.data, q, qd, np.zeros(n)),
        ),
        (
            "passive force (damping, springs, Coulomb)",
            d.qfrc_passive + d.qfrc_applied + truth.passive_torque(q, qd),
        ),
        ("actuator force (gear · ctrl)", d.qfrc_actuator - tau),
    )
    found = [
        (
            float(np.abs(v).max()),
            f"{what} differs from the truth's by {np.abs(v).max():.3g} "
            f"(joint '{truth.info.joints[int(np.argmax(np.abs(v)))]}')",
        )
        for what, v in terms
        if np.abs(v).max() > tol
    ]
    found += _constraints(m, d)
    if not found:
        found = [(0.0, "every term agrees at this state (the residual comes from elsewhere)")]
    return tuple(text for _, text in sorted(found, key=lambda x: -x[0]))


def _constraints(m: mujoco.MjModel, d: mujoco.MjData) -> list[tuple[float, str]]:
    """Constraint forces that act: joint limits, contacts, dry friction, equalities."""
    out = []
    for i in range(d.nefc):
        force, kind = float(abs(d.efc_force[i])), int(d.efc_type[i])
        if force == 0.0:
            continue
        if kind == _CNSTR.mjCNSTR_LIMIT_JOINT:
            what = (
                f"joint '{name_of(m, mujoco.mjtObj.mjOBJ_JOINT, int(d.efc_id[i]))}' is at its limit"
            )
        elif kind == _CNSTR.mjCNSTR_FRICTION_DOF:
            what = f"dry friction (frictionloss) acts on dof {int(d.efc_id[i])}"
        elif kind in (_CNSTR.mjCNSTR_EQUALITY,):
            what = "an equality constraint acts"
        else:
            c = d.contact[int(d.efc_id[i])]
            a, b = (name_of(m, mujoco.mjtObj.mjOBJ_GEOM, int(g)) for g in (c.geom1, c.geom2))
            what = f"geoms '{a}' and '{b}' are in contact"
        out.append((force, f"{what} (constraint force {force:.3g})"))
    return out


def check_random_states(
    path: str | Path, n_states: int = 200, seed: int = 0, qd_max: float = 3.0, u_max: float = 20.0
) -> TruthCheck:
    """The random-state check (module docstring)."""
    rng = np.random.default_rng(seed)
    worst = TruthCheck(-1.0, np.zeros(0), np.zeros(0), np.zeros(0), ())
    with open_plant("arm", path, physics_dt=1e-3) as arm:
        truth, plant = arm.truth, arm.sim
        for q, qd in zip(*sample_states(truth.info, n_states, rng, qd_max), strict=True):
            plant.reset(q, qd)
            plant.prepare()
            tau, u, _ = input_map(
                plant.M, rng.uniform(-u_max, u_max, truth.n), plant.tau_min, plant.tau_max
            )
            qacc = plant.qacc(tau)
            res = float(np.max(np.abs(qacc - (truth.f_one(q, qd) + u))))
            size = float(np.max(np.abs(qacc)))
            if worst.residual < 0 or res / max(1.0, size) > worst.relative:
                cond = float(np.linalg.cond(plant.M))
                worst = TruthCheck(res, q, qd, u, diagnose(truth, plant, tau), size, cond)
    return worst

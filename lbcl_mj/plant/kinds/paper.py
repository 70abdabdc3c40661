"""The paper's plant (Sec. VI): ẍ = f(x, ẋ) + u, f the analytic drift f1 or f2 (``plant.drift``).

MuJoCo integrates a model that must be ẍ = u by itself — two joints, M(q) = I, no gravity,
Coriolis or passive force — and the drift is added as a generalized force at every physics
step; the controller's u is the joint torque (the identity input map).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import mujoco
import numpy as np

from lbcl_mj.plant.mujoco_plant import Compiled
from lbcl_mj.plant.truth import PaperDrift

DOUBLE_INTEGRATOR_TOL = 1e-9  # |M − I| and |q̈| of the bare model at u = 0 [rad/s²]


@dataclass(frozen=True)
class PaperKind:
    name: str = "paper"
    input_map: str = "identity"
    rigid_body: bool = False

    def check(self, compiled: Compiled, options: Mapping[str, Any]) -> str | None:
        """A double integrator of two joints, or why not."""
        model, n, name = compiled.model, compiled.info.n, compiled.path.name
        if n != 2:
            return f"the paper's drifts f1, f2 are defined for 2 joints; {name} has {n}"
        d, M = mujoco.MjData(model), np.zeros((2, 2))
        for q, qd in np.random.default_rng(0).uniform(-1.0, 1.0, (5, 2, 2)):
            d.qpos[:], d.qvel[:] = q, qd
            mujoco.mj_forward(model, d)
            mujoco.mj_fullM(model, d, M)
            off = max(float(np.abs(M - np.eye(2)).max()), float(np.abs(d.qacc).max()))
            if off > DOUBLE_INTEGRATOR_TOL:
                return (
                    "plant.kind = 'paper' needs a model that is ẍ = u by itself (M(q) = I, no "
                    f"gravity, Coriolis or passive force); {name} is off by {off:.3g} at q = "
                    f"{np.round(q, 3).tolist()}: use plant.kind = 'arm'"
                )
        return None

    def truth(self, compiled: Compiled, options: Mapping[str, Any]) -> PaperDrift:
        return PaperDrift(options.get("drift", "f1"))


PAPER = PaperKind()

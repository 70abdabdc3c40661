"""An MJCF arm (any serial chain of n hinge or slide joints, one motor each): f by Pinocchio.

τ = M(q)·u makes the arm ẍ = f(q, q̇) + u with f = −M⁻¹(C q̇ + g + D q̇ + K(q − q_s) + τ_c)
(docs/decisions.md, "The robot arm"); the model intake (``plant/intake.py``) has already
refused what the truth cannot know. The smooth Coulomb friction, if the model has it, is the
force added to MuJoCo's step.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from lbcl_mj.plant.mujoco_plant import Compiled
from lbcl_mj.plant.truth import ArmTruth


@dataclass(frozen=True)
class ArmKind:
    name: str = "arm"
    input_map: str = "mass_matrix"
    rigid_body: bool = True

    def check(self, compiled: Compiled, options: Mapping[str, Any]) -> str | None:
        return None  # the intake has checked everything an arm must be

    def truth(self, compiled: Compiled, options: Mapping[str, Any]) -> ArmTruth:
        return ArmTruth(compiled)


ARM = ArmKind()

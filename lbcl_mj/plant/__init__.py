"""The plant (MuJoCo) and its ground truth (analytic for the paper plant, Pinocchio for the arm)."""

from lbcl_mj.plant.friction import CoulombFriction, read_friction
from lbcl_mj.plant.intake import ArmInfo, inspect_arm
from lbcl_mj.plant.mujoco_plant import MujocoPlant, load_model
from lbcl_mj.plant.paper_dynamics import DRIFTS, PaperDrift
from lbcl_mj.plant.truth import ArmTruth, pinocchio_model

__all__ = [
    "DRIFTS",
    "ArmInfo",
    "ArmTruth",
    "CoulombFriction",
    "MujocoPlant",
    "PaperDrift",
    "inspect_arm",
    "load_model",
    "pinocchio_model",
    "read_friction",
]

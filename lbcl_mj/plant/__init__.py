"""The plant (MuJoCo) and its ground truth: plant kinds (``kinds/``: the paper's double
integrator with an analytic drift, an MJCF arm with Pinocchio's), the model intake, the input
map, the forces added inside MuJoCo's step."""

from lbcl_mj.plant.friction import CoulombFriction, read_friction
from lbcl_mj.plant.intake import ArmInfo, inspect_arm
from lbcl_mj.plant.kinds import KINDS, Plant, PlantKind, get_kind, kind_names, open_plant
from lbcl_mj.plant.mujoco_plant import Compiled, MujocoPlant, compile_model, load_model
from lbcl_mj.plant.paper_dynamics import DRIFTS
from lbcl_mj.plant.truth import ArmTruth, PaperDrift, pinocchio_model

__all__ = [
    "DRIFTS",
    "KINDS",
    "ArmInfo",
    "ArmTruth",
    "Compiled",
    "CoulombFriction",
    "MujocoPlant",
    "PaperDrift",
    "Plant",
    "PlantKind",
    "compile_model",
    "get_kind",
    "inspect_arm",
    "kind_names",
    "load_model",
    "open_plant",
    "pinocchio_model",
    "read_friction",
]

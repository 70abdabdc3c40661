"""The plant (MuJoCo) and its ground truth."""

from lbcl_mj.plant.mujoco_plant import MujocoPlant, check_actuation, load_model
from lbcl_mj.plant.paper_dynamics import DRIFTS, PaperDrift

__all__ = ["DRIFTS", "MujocoPlant", "PaperDrift", "check_actuation", "load_model"]

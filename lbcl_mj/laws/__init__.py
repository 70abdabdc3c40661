"""Update laws (their family and their shared step), least-squares gain, projection, dither,
and the stack's excitation (Sec. IV)."""

from lbcl_mj.laws.dither import PLACEMENTS, dither
from lbcl_mj.laws.excitation import fe_monitor, numerical_rank, stack_information
from lbcl_mj.laws.family import (
    BASELINE,
    LAWS,
    LINEARIZED,
    OUTPUT,
    RESIDUALS,
    Law,
    get_law,
    law_names,
    paper_laws,
    register,
    unregister,
)
from lbcl_mj.laws.gain import GainState, eig_range, gain_inverse_rate, initial_gain, step_gain
from lbcl_mj.laws.projection import clip_to_set, outer_radius, smooth_projection
from lbcl_mj.laws.update import residuals, stack_residuals, theta_step, update_direction

__all__ = [
    "BASELINE",
    "LAWS",
    "LINEARIZED",
    "OUTPUT",
    "PLACEMENTS",
    "RESIDUALS",
    "GainState",
    "Law",
    "clip_to_set",
    "dither",
    "eig_range",
    "fe_monitor",
    "gain_inverse_rate",
    "get_law",
    "initial_gain",
    "law_names",
    "numerical_rank",
    "outer_radius",
    "paper_laws",
    "register",
    "residuals",
    "smooth_projection",
    "stack_information",
    "stack_residuals",
    "step_gain",
    "theta_step",
    "unregister",
    "update_direction",
]

"""Update laws, least-squares gain, projection and dither (Sec. IV)."""

from lbcl_mj.laws.dither import PLACEMENTS, dither
from lbcl_mj.laws.gain import GainState, eig_range, gain_inverse_rate, initial_gain, step_gain
from lbcl_mj.laws.projection import clip_to_set, outer_radius, smooth_projection
from lbcl_mj.laws.update import (
    LAWS,
    Law,
    effective_gains,
    get_law,
    stack_information,
    stack_residuals,
    theta_step,
    update_direction,
)

__all__ = [
    "LAWS",
    "PLACEMENTS",
    "GainState",
    "Law",
    "clip_to_set",
    "dither",
    "effective_gains",
    "eig_range",
    "gain_inverse_rate",
    "get_law",
    "initial_gain",
    "outer_radius",
    "smooth_projection",
    "stack_information",
    "stack_residuals",
    "step_gain",
    "theta_step",
    "update_direction",
]

"""The simulation: setup from a scenario, the measurement seam, the control step and the loop."""

from lbcl_mj.sim.loop import Simulated, divergence_reason, simulate
from lbcl_mj.sim.setup import (
    Setup,
    applicable_laws,
    build,
    build_network,
    initial_theta,
    offtraj_points,
)

__all__ = [
    "Setup",
    "Simulated",
    "applicable_laws",
    "build",
    "build_network",
    "divergence_reason",
    "initial_theta",
    "offtraj_points",
    "simulate",
]

"""The simulation: setup from a scenario, and the 100 Hz loop."""

from lbcl_mj.sim.loop import RunResult, simulate
from lbcl_mj.sim.setup import Setup, build, build_network, initial_theta, offtraj_points

__all__ = [
    "RunResult",
    "Setup",
    "build",
    "build_network",
    "initial_theta",
    "offtraj_points",
    "simulate",
]

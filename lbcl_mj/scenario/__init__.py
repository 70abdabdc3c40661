"""Scenarios: the schema (``schema.py``), TOML parsing and validation (``parse.py``), and the
fit of a scenario to its plant's model (``fit.py``)."""

from lbcl_mj.scenario.parse import load_scenario, scenario_from_dict
from lbcl_mj.scenario.schema import (
    InitialConfig,
    MetricsConfig,
    NetworkConfig,
    PlantConfig,
    ReferenceConfig,
    Scenario,
    SimConfig,
    StackConfig,
)

__all__ = [
    "InitialConfig",
    "MetricsConfig",
    "NetworkConfig",
    "PlantConfig",
    "ReferenceConfig",
    "Scenario",
    "SimConfig",
    "StackConfig",
    "load_scenario",
    "scenario_from_dict",
]

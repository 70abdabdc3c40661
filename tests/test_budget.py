"""The memory limit counts the process's own memory: a run whose arrays fit under the limit
but not together with the process (Python, MuJoCo, Pinocchio, the compiled step) is refused,
naming the key and the process's share."""

from __future__ import annotations

import pytest
from conftest import REPO

from lbcl_mj.errors import ScenarioError
from lbcl_mj.scenario import load_scenario
from lbcl_mj.scenario.budget import LIMIT_GB, PROCESS, GiB, run_bytes

ARM = REPO / "scenarios" / "arm" / "circular.toml"


def _duration_for(arrays: float) -> float:
    """The arm circle's duration [s] whose run arrays take ``arrays`` bytes."""
    sc = load_scenario(ARM)
    parts = run_bytes(sc, 2)
    fixed = sum(v for k, v in parts.items() if k != "sim.duration")
    return sc.sim.duration * (arrays - fixed) / parts["sim.duration"]


def test_a_run_that_fits_only_without_the_process_is_refused():
    just_under = _duration_for(LIMIT_GB * GiB - PROCESS / 2)  # the arrays alone fit
    with pytest.raises(ScenarioError, match=r"'sim.duration'.*the process itself 0.29"):
        load_scenario(ARM, {"sim.duration": just_under})
    fits = _duration_for(LIMIT_GB * GiB - 2 * PROCESS)
    assert load_scenario(ARM, {"sim.duration": fits}).sim.duration == fits

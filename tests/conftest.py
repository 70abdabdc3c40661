"""Shared helpers: the shipped scenarios, shortened or changed where a test needs it."""

from __future__ import annotations

import dataclasses
import os
import sys
import tempfile
from pathlib import Path

import pytest
from hypothesis import settings

from lbcl_mj.scenario import Scenario, load_scenario

# Property tests draw the same examples on every run, so that a commit's verdict does not
# depend on luck (a random draw once found Γ⁻¹ = I + 1e-156·… breaking the monitors'
# eigenvalues, now an explicit @example); LBCL_MJ_HYPOTHESIS=explore draws fresh, random
# examples on each run, to hunt for new ones.
settings.register_profile("gate", derandomize=True)
settings.register_profile("explore", derandomize=False)
settings.load_profile(os.environ.get("LBCL_MJ_HYPOTHESIS", "gate"))

REPO = Path(__file__).resolve().parents[1]
PAPER = REPO / "scenarios" / "paper"
ARM = REPO / "scenarios" / "arm"


@pytest.fixture(scope="session", autouse=True)
def _private_caches():
    """The oracle's θ* cache of the test session in a fresh folder: never the user's, and
    never a θ* left by an earlier session (studies/oracle.py)."""
    with tempfile.TemporaryDirectory(prefix="lbcl_mj_cache_") as folder:
        old = os.environ.get("LBCL_MJ_CACHE")
        os.environ["LBCL_MJ_CACHE"] = folder
        yield
        if old is None:
            os.environ.pop("LBCL_MJ_CACHE", None)
        else:
            os.environ["LBCL_MJ_CACHE"] = old


def changed(sc: Scenario, duration: float | None = None, **sections) -> Scenario:
    """``sc`` with ``sim.duration`` and any ``section={field: value}`` replaced."""
    changes = {}
    if duration is not None:
        changes["sim"] = dataclasses.replace(sc.sim, duration=duration)
    for sec, fields in sections.items():
        changes[sec] = dataclasses.replace(changes.get(sec, getattr(sc, sec)), **fields)
    return dataclasses.replace(sc, **changes)


def paper_scenario(
    name: str = "f1_circular", duration: float | None = None, **sections
) -> Scenario:
    """A paper scenario, optionally shortened; ``sections`` maps section → {field: value}."""
    return changed(load_scenario(PAPER / f"{name}.toml"), duration, **sections)


def arm_scenario(name: str = "circular", duration: float | None = None, **sections) -> Scenario:
    """An arm scenario (scenarios/arm/NAME.toml), optionally shortened or changed."""
    return changed(load_scenario(ARM / f"{name}.toml"), duration, **sections)


def pytest_collection_finish(session: pytest.Session) -> None:
    """When an installed-wheel test is selected, start its wheel build now — and, for the slow
    one, its first compiled run, ≈ 100 s of one core (tests/test_installed.py, ``Early``) —
    beside the tests collected before it instead of after them. Not in a pytest-xdist worker
    (every worker collects every test): there the fixture starts it where it is needed."""
    if session.config.option.collectonly or os.environ.get("PYTEST_XDIST_WORKER"):
        return
    items = [i for i in session.items if getattr(i, "module", None) is not None]
    ours = [i for i in items if i.module.__name__ == "test_installed"]
    if ours:
        ours[0].module.start(cold=any(i.get_closest_marker("slow") for i in ours))


def pytest_sessionfinish(session: pytest.Session) -> None:
    module = sys.modules.get("test_installed")
    for early in getattr(module, "STARTED", []):
        early.stop()

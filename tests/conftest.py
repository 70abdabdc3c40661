"""Shared helpers: the paper scenarios, shortened when a test needs only a few seconds."""

from __future__ import annotations

import dataclasses
from pathlib import Path

from lbcl_mj.scenario import Scenario, load_scenario

REPO = Path(__file__).resolve().parents[1]
PAPER = REPO / "scenarios" / "paper"


def paper_scenario(
    name: str = "f1_circular", duration: float | None = None, **sections
) -> Scenario:
    """A paper scenario, optionally shortened; ``sections`` maps section → {field: value}."""
    sc = load_scenario(PAPER / f"{name}.toml")
    changes = {}
    if duration is not None:
        changes["sim"] = dataclasses.replace(sc.sim, duration=duration)
    for sec, fields in sections.items():
        changes[sec] = dataclasses.replace(changes.get(sec, getattr(sc, sec)), **fields)
    return dataclasses.replace(sc, **changes)

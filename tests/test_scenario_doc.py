"""docs/scenario.md is the schema's own reference (scenario/reference.py): it fails here when
the schema changed and the file was not rewritten, and every key of the schema is in it."""

from __future__ import annotations

import dataclasses
import typing

from conftest import REPO

from lbcl_mj.scenario.reference import markdown
from lbcl_mj.scenario.schema import NOT_FROM_TOML, Scenario


def test_docs_scenario_md_is_written_from_the_schema():
    written = (REPO / "docs" / "scenario.md").read_text(encoding="utf-8")
    assert written == markdown(), "stale: run `python -m lbcl_mj.scenario.reference`"


def test_every_key_is_documented_with_a_meaning():
    text = markdown()
    hints = typing.get_type_hints(Scenario)
    for f in dataclasses.fields(Scenario):
        cls = hints[f.name]
        if f.name in NOT_FROM_TOML:
            continue
        if not dataclasses.is_dataclass(cls):
            assert f"| `{f.name}` |" in text
            continue
        section = text.split(f"## [{f.name}]")[1].split("\n## ")[0]
        for g in dataclasses.fields(cls):
            row = next(line for line in section.splitlines() if line.startswith(f"| `{g.name}` |"))
            assert not row.endswith("|  |"), f"{f.name}.{g.name} has no comment in the schema"

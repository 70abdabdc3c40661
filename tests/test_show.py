"""``lbcl-mj show``: a scenario resolved as TOML loads back as the same scenario, for every
shipped one and with --set changes."""

from __future__ import annotations

import pytest
from conftest import REPO

from lbcl_mj.cli import main
from lbcl_mj.scenario import load_scenario
from lbcl_mj.scenario.show import resolved_toml

SCENARIOS = sorted((REPO / "scenarios").rglob("*.toml"))
IGNORED = ("source", "notes", "changes")  # where it came from, not what it is


def _same(a, b) -> None:
    da, db = a.to_dict(), b.to_dict()
    for key in IGNORED:
        da.pop(key), db.pop(key)
    da["plant"]["model"] = db["plant"]["model"] = ""  # relative in the file, absolute shown
    assert a.model_path().resolve() == b.model_path().resolve()
    assert da == db


@pytest.mark.parametrize("path", SCENARIOS, ids=lambda p: str(p.relative_to(REPO)))
def test_every_shipped_scenario_shown_loads_back_as_itself(path, tmp_path):
    sc = load_scenario(path)
    shown = tmp_path / "shown.toml"
    shown.write_text(resolved_toml(sc), encoding="utf-8")
    _same(sc, load_scenario(shown))


def test_show_prints_the_changes_and_every_default(tmp_path, capsys):
    assert main(["show", "arm/circular", "--set", "stack.policy=maxmin", "--duration", "5"]) == 0
    text = capsys.readouterr().out
    assert "# --set stack.policy=" in text and 'policy = "maxmin"' in text
    assert "duration = 5.0" in text and "[sensing]" in text and "# counts = (not set)" in text
    shown = tmp_path / "s.toml"
    shown.write_text(text, encoding="utf-8")
    changed = load_scenario("arm/circular", {"stack.policy": "maxmin", "sim.duration": 5.0})
    _same(changed, load_scenario(shown))

"""Overrides keep the file's values (reliability class 2): a table given to --set merges into
the file's section; of --duration and --set sim.duration the later wins; a malformed key is
refused naming the argument as typed."""

from __future__ import annotations

from conftest import ARM

from lbcl_mj.cli import main
from lbcl_mj.cli.args import parser
from lbcl_mj.cli.commands import _changes
from lbcl_mj.scenario import load_scenario


def test_a_table_merges_into_the_files_section(tmp_path):
    path = tmp_path / "s.toml"
    text = (
        (ARM / "circular.toml")
        .read_text()
        .replace(
            'model = "../../models/scene_arm2dof.xml"',
            f'model = "{ARM.parent.parent / "models" / "scene_arm2dof.xml"}"',
        )
    )
    path.write_text(text + '\n[sensing]\nvelocity = "difference"\nposition_noise = 1e-4\n')
    sc = load_scenario(path, {"sensing": {"delay": 2}})
    assert sc.sensing.delay == 2  # the table's key set …
    assert sc.sensing.velocity == "difference" and sc.sensing.position_noise == 1e-4  # … kept


def test_the_later_of_duration_and_set_wins(tmp_path):
    p = parser()
    a = p.parse_args(["run", "arm/circular", "--duration", "5", "--set", "sim.duration=7"])
    b = p.parse_args(["run", "arm/circular", "--set", "sim.duration=7", "--duration", "5"])
    assert _changes(a) == {"sim.duration": 7} and _changes(b) == {"sim.duration": 5.0}


def test_a_malformed_key_names_the_argument_as_typed(tmp_path, capsys):
    assert main(["run", "arm/circular", "--set", ".duration=1", "--out", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert "argument --set" in err and "'.duration=1'" in err and "not a dotted scenario key" in err

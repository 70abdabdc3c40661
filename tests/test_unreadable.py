"""Files a user names that cannot be read end in one line and exit 2 — never a traceback; a
closed stdout is not an error (the files are complete)."""

from __future__ import annotations

import os
import subprocess
import sys

import pytest
from conftest import ARM

from lbcl_mj.cli import main


@pytest.mark.skipif(os.geteuid() == 0, reason="root reads every file")
def test_a_scenario_the_user_may_not_read(tmp_path, capsys):
    path = tmp_path / "s.toml"
    path.write_text((ARM / "circular.toml").read_text())
    path.chmod(0)
    assert main(["run", str(path), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "cannot read it" in err[0] and "s.toml" in err[0]


def test_a_scenario_that_is_a_folder_or_a_model_that_is_a_symlink_loop(tmp_path, capsys):
    folder = tmp_path / "dir.toml"
    folder.mkdir()
    assert main(["run", str(folder), "--out", str(tmp_path / "o")]) == 2
    assert len(capsys.readouterr().err.strip().splitlines()) == 1
    loop = tmp_path / "loop.xml"
    loop.symlink_to(loop)
    text = (ARM / "circular.toml").read_text().replace("../../models/scene_arm2dof.xml", "loop.xml")
    (tmp_path / "s.toml").write_text(text)
    assert main(["run", str(tmp_path / "s.toml"), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "plant.model" in err[0]


def test_a_reader_that_closes_the_pipe_early_is_not_an_error(tmp_path):
    cmd = [sys.executable, "-m", "lbcl_mj", "run", "arm/circular", "--duration", "0.5"]
    cmd += ["--out", str(tmp_path / "o")]
    shell = " ".join(cmd) + " | true"  # the reader is gone before the first line is written
    done = subprocess.run(
        ["bash", "-o", "pipefail", "-c", shell], capture_output=True, text=True, cwd=tmp_path
    )
    assert "Traceback" not in done.stderr and "BrokenPipe" not in done.stderr
    assert (tmp_path / "o" / "results.json").is_file()


@pytest.mark.parametrize(
    "model",
    [
        "this is not XML",
        '<mujoco><worldbody><body><inertial mass="nan" pos="0 0 0" diaginertia="1 1 1"/>'
        "<joint/></body></worldbody></mujoco>",
        '<mujoco><include file="missing.xml"/></mujoco>',
    ],
)
def test_a_model_mujoco_refuses_is_one_line(tmp_path, capsys, model):
    (tmp_path / "m.xml").write_text(model)
    text = (ARM / "circular.toml").read_text().replace("../../models/scene_arm2dof.xml", "m.xml")
    (tmp_path / "s.toml").write_text(text)
    assert main(["run", str(tmp_path / "s.toml"), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "m.xml" in err[0], err

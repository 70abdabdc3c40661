"""The Python API (lbcl_mj/api.py): the CLI's numbers to the bit, folders that read back,
shipped names from any folder, the example script."""

from __future__ import annotations

import os
import subprocess
import sys

import numpy as np
import pytest
from conftest import REPO

import lbcl_mj
from lbcl_mj.cli import main
from lbcl_mj.errors import ScenarioError
from lbcl_mj.scoring.metrics import deterministic

SHORT = {"sim.duration": 2.0}


def same_series(a: dict, b: dict) -> bool:
    keys = set(a) - {"step_wall"}  # wall time per step: a clock reading
    return set(a) == set(b) and all(np.array_equal(a[k], b[k], equal_nan=True) for k in keys)


def test_the_apis_run_is_the_clis_run_to_the_bit(tmp_path):
    r = lbcl_mj.run("arm/circular", law="alg2", seed=3, changes=SHORT)
    out = tmp_path / "cli"
    args = ["run", "scenarios/arm/circular.toml", "--law", "alg2", "--seed", "3"]
    assert main([*args, "--set", "sim.duration=2.0", "--out", str(out), "-q"]) == 0
    cli = lbcl_mj.load(out)
    assert same_series(r.series, cli.series)
    np.testing.assert_array_equal(r.theta_final, cli.theta_final)
    assert cli.law == "alg2" and cli.seed == 3 and cli.scenario == r.scenario


def test_a_saved_run_loads_back_equal(tmp_path):
    r = lbcl_mj.run("arm/circular", changes=SHORT)
    back = lbcl_mj.load(r.save(tmp_path / "run"))
    assert isinstance(back, lbcl_mj.Run) and back.scenario == r.scenario
    assert back.scenario.changes == (("sim.duration", 2.0),)
    assert same_series(back.series, r.series)
    np.testing.assert_array_equal(back.theta0, r.theta0)
    m, b = deterministic(r.metrics), deterministic(back.metrics)
    for key, value in m.items():  # strict JSON writes NaN as null
        assert b[key] == value or (b[key] is None and value != value), key


def test_the_series_table_has_one_row_per_step_and_its_units():
    r = lbcl_mj.run("arm/circular", changes=SHORT)
    df = r.to_dataframe()
    assert len(df) == r.metrics["steps"] and df.index.name == "t"
    np.testing.assert_array_equal(df["q[2]"].to_numpy(), r.series["q"][:, 1])
    units = df.attrs["units"]
    assert units["q[1]"] == "rad" and units["tau[2]"] == "N m" and units["f_off_err"] == "rad/s²"
    assert "theta[1]" not in df and "theta[28]" in r.to_dataframe(theta=True)
    assert r.units["f"] == "rad/s²" and r.units["t"] == "s"


def test_shipped_names_load_from_any_folder_and_a_model_is_not_a_scenario(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    for name in ("arm/circular", "arm/circular.toml", "scenarios/arm/circular.toml"):
        sc = lbcl_mj.load_scenario(name)
        assert sc.name == "arm_circular" and sc.source == "scenarios/arm/circular.toml"
    with pytest.raises(ScenarioError, match=r"a model \(MJCF/XML\), not a scenario"):
        lbcl_mj.load_scenario("models/scene_arm2dof.xml")
    with pytest.raises(ScenarioError, match=r"sim\.duration"):
        lbcl_mj.load_scenario("arm/circular", {"sim.duration": -1.0})


def test_importing_the_package_stays_light():
    code = "import sys, lbcl_mj; print('mujoco' in sys.modules, callable(lbcl_mj.run))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.split() == ["False", "True"]


def test_the_example_script_runs(tmp_path):
    env = {**os.environ, "PYTHONPATH": str(REPO)}
    script = REPO / "examples" / "quickstart.py"
    out = subprocess.run(
        [sys.executable, str(script), "3", str(tmp_path / "qs")],
        capture_output=True,
        text=True,
        cwd=tmp_path,
        env=env,
    )
    assert out.returncode == 0, out.stderr[-2000:]
    assert (
        "Run(arm_circular, alg1, seed 0" in out.stdout and "Comparison(arm_circular" in out.stdout
    )
    assert (tmp_path / "qs" / "compare" / "report.md").is_file()
    assert (tmp_path / "qs" / "run" / "series.npz").is_file()

"""Scenario files: all load; bad input gives one clear error naming the file and the key."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from conftest import REPO

from lbcl_mj import ScenarioError
from lbcl_mj.cli import main
from lbcl_mj.scenario import load_scenario
from lbcl_mj.sim import build

SCENARIOS = sorted((REPO / "scenarios").rglob("*.toml"))
MODEL = (REPO / "models" / "paper_plant.xml").as_posix()


def write(tmp_path: Path, body: str) -> Path:
    path = tmp_path / "s.toml"
    path.write_text(body + f'\n[plant]\nmodel = "{MODEL}"\n')
    return path


@pytest.mark.parametrize("path", SCENARIOS, ids=lambda p: str(p.relative_to(REPO)))
def test_every_scenario_file_loads_and_builds_a_consistent_run(path):
    """Its model, truth, network, reference and initial state fit together: one joint count,
    a whole number of control steps, a finite reference and truth at the start."""
    sc = load_scenario(path)
    setup = build(sc)
    try:
        n = setup.plant.n
        assert setup.net.n_in == 2 * n and setup.net.n_out == n == len(sc.initial.q)
        assert setup.steps * sc.sim.control_dt == pytest.approx(sc.sim.duration, rel=1e-12)
        x_d, xdot_d, xdd_d = setup.reference(0.0)
        assert x_d.shape == xdot_d.shape == xdd_d.shape == (n,) and np.isfinite(xdd_d).all()
        f0 = setup.truth(np.r_[sc.initial.q, sc.initial.qd][None])
        assert f0.shape == (1, n) and np.isfinite(f0).all()
        assert setup.f_ot.shape == (sc.metrics.offtraj_points, n)
    finally:
        setup.plant.close()


def test_paper_scenarios_carry_every_value_of_sec_vi():
    sc = load_scenario(REPO / "scenarios" / "paper" / "f2_sinusoid.toml")
    g = sc.gains
    assert (g.alpha1, g.alpha2, g.k1, g.k_delta, g.beta) == (15, 50, 40, 20, 0.01)
    assert (g.gamma1, g.gamma2, g.gamma3) == (0.12, 0.005, 0.001)
    assert (sc.stack.t_delta, sc.stack.window, sc.stack.refresh) == (3.0, 200, 5)
    assert sc.initial.q == [1.0472, -0.5236] and sc.network.widths == [2, 2, 2]
    assert sc.plant.drift == "f2" and sc.sim.duration == 100.0 and sc.sim.control_dt == 0.01


@pytest.mark.parametrize(
    ("body", "key", "text"),
    [
        ("[gains]\nk11 = 3.0\n", "gains.k11", "unknown key"),
        ("[gainz]\nk1 = 3.0\n", "gainz", "unknown key"),
        ('[gains]\nk1 = "forty"\n', "gains.k1", "expected float"),
        ("[gains]\nk1 = -40.0\n", "gains.k1", "must be > 0"),
        ("[gains]\ngamma1 = -0.1\n", "gains.gamma1", "must be ≥ 0"),
        ("[stack]\nwindow = 0\n", "stack.window", "must be ≥ 1"),
        ("[stack]\nwindow = 2.5\n", "stack.window", "expected int"),
        ('[network]\nactivation = "relu"\n', "network.activation", "expected one of"),
        ("[initial]\nq = [1.0]\n", "initial.q", "expected 2 values"),
        ("[sim]\nphysics_dt = 0.003\n", "sim.physics_dt", "must divide"),
        ("[gains]\nGamma0 = 1e5\n", "gains.Gamma0", "strictly between"),
        ("[gain]\ngamma0 = 1.0\n", "gain.gamma0", "renamed: write it as gains.Gamma0"),
        ("[gain]\n", "gain", "no section [gain] — did you mean [gains]?"),
        ("[gain]\ngamma1 = 0.2\n", "gain.gamma1", "[gains] takes Gamma0, Gamma_lambda_max"),
        ("[gains]\ngama1 = 0.2\n", "gains.gama1", "unknown key — did you mean 'gamma1'?"),
        ('law = "alg3"\n', "law", "got 'alg3' — did you mean 'alg2'?"),
        ("gains = 3\n", "gains", "expected a table"),
    ],
)
def test_bad_values_name_file_and_key(tmp_path, body, key, text):
    path = write(tmp_path, body)
    with pytest.raises(ScenarioError) as info:
        load_scenario(path)
    msg = str(info.value)
    assert str(path) in msg and f"'{key}'" in msg and text in msg


def test_missing_file_and_missing_model(tmp_path):
    with pytest.raises(ScenarioError, match="scenario file not found"):
        load_scenario(tmp_path / "absent.toml")
    with pytest.raises(ScenarioError, match="did you mean 'arm/circular'"):  # a shipped name's typo
        load_scenario("arm/circuler")
    path = tmp_path / "m.toml"
    path.write_text('[plant]\nmodel = "no/such.xml"\n')
    with pytest.raises(ScenarioError, match=r"'plant.model'.*model file not found"):
        load_scenario(path)


def test_invalid_toml_is_reported(tmp_path):
    path = tmp_path / "broken.toml"
    path.write_text("[gains\nk1 = 3\n")
    with pytest.raises(ScenarioError, match="not valid TOML"):
        load_scenario(path)


def test_cli_prints_one_line_and_exits_2(tmp_path, capsys):
    path = write(tmp_path, "[stack]\nwindow = 0\n")
    assert main(["run", str(path), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "stack.window" in err[0] and str(path) in err[0]
    assert not (tmp_path / "o").exists()

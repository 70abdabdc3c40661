"""End-to-end short runs: files, determinism, θ̂(0) input, divergence and saturation."""

from __future__ import annotations

import itertools
import json
from pathlib import Path

import numpy as np
import pytest
from conftest import REPO, arm_scenario, paper_scenario

from lbcl_mj import ConfigError
from lbcl_mj.cli import main
from lbcl_mj.runs import load_theta0, run
from lbcl_mj.scoring.metrics import deterministic
from lbcl_mj.studies.jobs import Job, run_jobs

MODEL = REPO / "models" / "paper_plant.xml"
REQUIRED = ("rms_e", "rms_u", "rms_f", "rms_f_offtraj", "final_theta_norm", "diverged", "wall_s")


def short_toml(tmp_path: Path, extra: str = "", model: Path = MODEL, duration: float = 4.0) -> Path:
    path = tmp_path / "short.toml"
    path.write_text(
        f'name = "short"\n[sim]\nduration = {duration}\n[plant]\nmodel = "{model.as_posix()}"\n'
        + extra
    )
    return path


def test_run_command_writes_results(tmp_path):
    out = tmp_path / "run"
    assert (
        main(["run", str(short_toml(tmp_path)), "--law", "alg2", "--seed", "4", "--out", str(out)])
        == 0
    )
    res = json.loads((out / "results.json").read_text())
    assert all(k in res for k in REQUIRED)
    assert res["law"] == "alg2" and res["seed"] == 4 and res["diverged"] is False
    assert res["scenario"]["sim"]["duration"] == 4.0 and res["scenario"]["gains"]["k1"] == 40.0
    assert res["steps"] == 400 and 0 < res["rms_e"] < 1 and res["wall_s"] > 0
    series = np.load(out / "series.npz")
    assert series["e"].shape == (400, 2)
    np.testing.assert_allclose(
        np.sqrt(np.mean(np.sum(series["e"] ** 2, 1))), res["rms_e"], rtol=1e-12
    )
    theta0 = np.load(out / "theta0.npy")
    assert np.array_equal(theta0, np.random.default_rng(4).uniform(-1, 1, 28))


def test_same_seed_same_numbers_bit_for_bit():
    sc = paper_scenario("f2_sinusoid", duration=4.0)
    a, _ = run(sc, "alg1", 7)
    b, _ = run(sc, "alg1", 7)
    for key in set(a.series) - {"step_wall"}:  # all but the wall-clock timing
        assert np.array_equal(a.series[key], b.series[key], equal_nan=True), key


def test_pool_and_in_process_agree_bit_for_bit(tmp_path):
    path = str(short_toml(tmp_path, duration=3.5))
    jobs = [Job(path, law, 1) for law in ("alg1", "baseline")]
    serial = run_jobs(jobs, workers=1)
    pooled = run_jobs(jobs, workers=2)
    for s, p in zip(serial, pooled, strict=True):
        assert deterministic(s["metrics"]) == deterministic(p["metrics"])


def test_theta0_file_is_used_and_checked(tmp_path):
    theta = np.random.default_rng(9).uniform(-0.5, 0.5, 28)
    good = tmp_path / "theta.npy"
    np.save(good, theta)
    out = tmp_path / "o"
    assert main(["run", str(short_toml(tmp_path)), "--theta0", str(good), "--out", str(out)]) == 0
    assert np.array_equal(np.load(out / "theta0.npy"), theta)
    bad = tmp_path / "short_theta.npy"
    np.save(bad, theta[:5])
    with pytest.raises(ConfigError, match=r"length ρ = 28, got shape \(5,\)"):
        load_theta0(bad, 28)
    assert main(["run", str(short_toml(tmp_path)), "--theta0", str(bad), "--out", str(out)]) == 2


def test_divergence_is_detected_and_reported(tmp_path, capsys):
    """k1·dt = 3 > 2 makes the discrete loop unstable (motors unlimited here, so nothing
    saturates and hides it): the run stops with its partial metrics."""
    free = tmp_path / "paper_plant_unlimited.xml"
    free.write_text(MODEL.read_text().replace('ctrlrange="-1000 1000"', 'ctrllimited="false"'))
    path = short_toml(tmp_path, "[gains]\nk1 = 300.0\n", model=free, duration=20.0)
    out = tmp_path / "div"
    assert main(["run", str(path), "--out", str(out)]) == 3
    res = json.loads((out / "results.json").read_text())
    assert res["diverged"] is True and res["divergence_reason"]
    assert 0 < res["steps"] < res["steps_planned"]
    assert res["rms_e"] is not None and np.isfinite(res["rms_e"])
    assert "diverged after" in capsys.readouterr().err


def test_saturation_is_counted(tmp_path):
    low = tmp_path / "paper_plant_low.xml"
    low.write_text(MODEL.read_text().replace('ctrlrange="-1000 1000"', 'ctrlrange="-20 20"'))
    path = short_toml(tmp_path, model=low, duration=3.0)
    from lbcl_mj.scenario import load_scenario

    result, _ = run(load_scenario(path), "alg1", 0)
    assert result.metrics["saturated_steps"] > 0
    assert np.abs(result.series["u"]).max() <= 20.0


def test_failed_run_leaves_earlier_results_intact(tmp_path):
    out = tmp_path / "o"
    assert main(["run", str(short_toml(tmp_path)), "--out", str(out)]) == 0
    before = (out / "results.json").read_bytes()
    np.save(tmp_path / "bad.npy", np.zeros(3))
    assert (
        main(
            [
                "run",
                str(short_toml(tmp_path)),
                "--theta0",
                str(tmp_path / "bad.npy"),
                "--out",
                str(out),
            ]
        )
        == 2
    )
    assert (out / "results.json").read_bytes() == before
    assert not [p for p in out.iterdir() if p.name.startswith(".")]


def test_tracking_error_envelope_strictly_decreases_through_the_transient():
    """Lyapunov spirit (Theorem Algorithm1): max ‖e‖ over successive 0.25 s windows of the
    first 2 s strictly decreases, for every law, and stays below 2 mrad after 1 s."""
    for law in ("alg1", "alg2", "baseline"):
        result, _ = run(paper_scenario("f1_circular", duration=2.0), law, 0)
        t, e = result.series["t"], np.linalg.norm(result.series["e"], axis=1)
        peaks = [e[(t >= a) & (t < a + 0.25)].max() for a in np.arange(0.0, 2.0, 0.25)]
        assert all(b < a for a, b in itertools.pairwise(peaks)), (law, peaks)
        assert e[t >= 1.0].max() < 2e-3


def test_compile_command_compiles_what_a_run_then_loads(tmp_path, capsys):
    assert main(["compile"]) == 0
    assert "compiled and cached" in capsys.readouterr().out
    res, _ = run(arm_scenario(duration=2.0), "baseline", 0)
    assert res.metrics["step_compiled"] is False  # loaded: one compile serves every law

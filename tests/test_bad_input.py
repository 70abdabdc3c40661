"""Bad input, interruptions and sweeps that lose nothing: every refusal is one line, exit 2,
quick and before any file is written; Ctrl-C stops a sweep at once and a resume completes it."""

from __future__ import annotations

import json
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from conftest import REPO

from lbcl_mj.cli import main
from lbcl_mj.studies.sweep import load_results, plan, sweep, unmodified_paper

MODEL = (REPO / "models" / "paper_plant.xml").as_posix()
ARM_MODEL = (REPO / "models" / "scene_arm2dof.xml").as_posix()


def scenario(folder: Path, body: str = "", name: str = "s", model: str = MODEL) -> Path:
    path = folder / f"{name}.toml"
    path.write_text(
        f'name = "{name}"\n{body}\n[plant]\nmodel = "{model}"\n'
        if "[plant]" not in body
        else f'name = "{name}"\n{body}\n'
    )
    return path


def refused(tmp_path: Path, capsys, args: list[str], words: str) -> None:
    """Exit 2 in one line containing ``words``, under 10 s, and no output folder."""
    t0 = time.perf_counter()
    assert main(args) == 2
    assert time.perf_counter() - t0 < 10
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and words in err[0] and "Traceback" not in err[0], err
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize(
    ("body", "words"),
    [
        ("[sim]\nduration = 1e12", "'sim.duration': this run would need"),
        ("[sim]\nduration = 1e6", "'sim.duration': this run would need"),
        ("[stack]\nwindow = 1000000000", "'stack.window': this run would need"),
        ("[metrics]\nofftraj_points = 10000000000", "'metrics.offtraj_points': this run"),
        ("[network]\nwidths = [100000]", "'network.widths': this run would need"),
        ("[sim]\nduration = 0.001", "shorter than one control period"),
    ],
)
def test_sizes_are_refused_before_running_with_the_figure(tmp_path, capsys, body, words):
    args = ["run", str(scenario(tmp_path, body)), "--out", str(tmp_path / "out")]
    refused(tmp_path, capsys, args, words)


@pytest.mark.parametrize("name", ["../../x", "/tmp/abs", "a/b", "..", ".hidden", "x" * 101])
def test_a_name_is_a_name(tmp_path, capsys, name):
    path = tmp_path / "n.toml"
    path.write_text(f'name = "{name}"\n[plant]\nmodel = "{MODEL}"\n')
    refused(tmp_path, capsys, ["run", str(path), "--out", str(tmp_path / "out")], "is not a name")


def test_the_oracle_fit_of_compare_is_budgeted_and_a_bad_dask_address_is_named(tmp_path, capsys):
    sc = scenario(tmp_path, "[oracle]\nomega_points = 100000000")
    refused(
        tmp_path,
        capsys,
        ["compare", str(sc), "--out", str(tmp_path / "out")],
        "'oracle.omega_points': the oracle fit would need",
    )
    refused(
        tmp_path,
        capsys,
        [
            "sweep",
            str(scenario(tmp_path, name="d")),
            "--dask",
            "nonsense",
            "--out",
            str(tmp_path / "out"),
        ],
        "--dask nonsense",
    )


def test_output_locations_are_checked_before_running(tmp_path, capsys):
    sc = str(scenario(tmp_path, "[sim]\nduration = 30.0"))
    afile = tmp_path / "afile"
    afile.write_text("keep me")
    for args, words in (
        (["run", sc, "--out", str(afile)], "--out"),
        (["run", sc, "--out", str(afile / "sub")], "is a file"),
        (["run", sc, "--out", str(tmp_path / "o"), "--rrd", str(tmp_path)], "--rrd"),
        (["sweep", sc, "--out", str(afile)], "--out"),
        (["compare", sc, "--out", str(afile)], "--out"),
    ):
        refused(tmp_path, capsys, args, words)
    assert afile.read_text() == "keep me" and not (tmp_path / "o").exists()


def test_typed_arguments_are_one_line_errors(tmp_path, capsys):
    sc = str(scenario(tmp_path))
    for args, words in (
        (["run", sc, "--seed", "-1"], "argument --seed: expected an integer ≥ 0"),
        (["run", sc, "--seed", "x"], "argument --seed"),
        (["sweep", sc, "--seeds", "5:2", "--out", "o"], "no seeds"),
        (["sweep", sc, "--seeds", "0:1000000", "--out", "o"], "at most 100000"),
        (["sweep", sc, "--workers", "0", "--out", "o"], "argument --workers"),
        (["sweep", sc, "--laws", "alg9", "--out", "o"], "unknown law"),
        (["check-truth", ARM_MODEL, "--tol", "nan"], "argument --tol"),
    ):
        refused(tmp_path, capsys, args, words)


@pytest.mark.parametrize(
    ("make", "words"),
    [
        (lambda p: np.savez(p, theta=np.zeros(28)), "a .npz archive"),
        (lambda p: p.write_text("0.1 0.2 0.3\n"), "not a .npy file"),
        (lambda p: np.save(p, np.zeros(28, complex)), "complex128 values; expected real"),
        (lambda p: np.save(p, np.array(["a"] * 28)), "values; expected real"),
        (lambda p: np.save(p, np.zeros(5)), "length ρ = 28"),
    ],
)
def test_theta0_files_are_checked(tmp_path, capsys, make, words):
    path = tmp_path / "theta.npy"
    make(path)
    if not path.exists():  # np.savez appends .npz
        path = next(tmp_path.glob("theta.npy*"))
    refused(
        tmp_path,
        capsys,
        ["run", str(scenario(tmp_path)), "--theta0", str(path), "--out", str(tmp_path / "out")],
        words,
    )


def test_paper_kind_needs_a_double_integrator(tmp_path, capsys):
    path = scenario(
        tmp_path, f'[plant]\nkind = "paper"\nmodel = "{ARM_MODEL}"\n[initial]\nq = [0.8, -0.2]'
    )
    refused(
        tmp_path,
        capsys,
        ["run", str(path), "--out", str(tmp_path / "out")],
        "needs a model that is ẍ = u by itself",
    )
    one = REPO / "models" / "scene_linear_axis.xml"
    path = scenario(tmp_path, f'[plant]\nmodel = "{one.as_posix()}"\n', name="small")
    refused(
        tmp_path, capsys, ["run", str(path), "--out", str(tmp_path / "out")], "defined for 2 joints"
    )


def test_zero_drift_and_a_first_step_divergence_write_valid_outputs(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # MuJoCo must not leave MUJOCO_LOG.TXT here
    zero = scenario(
        tmp_path, f'[sim]\nduration = 1.0\n[plant]\ndrift = "zero"\nmodel = "{MODEL}"', name="zero"
    )
    assert main(["run", str(zero), "--out", "z"]) == 0
    res = json.loads(Path("z/results.json").read_text())
    assert res["rel_f"] is None and res["rms_f_reference"] == 0.0 and res["rms_f"] > 0
    free = tmp_path / "free.xml"
    free.write_text(
        Path(MODEL).read_text().replace('ctrlrange="-1000 1000"', 'ctrllimited="false"')
    )
    fast = scenario(
        tmp_path,
        f'[sim]\nduration = 1.0\n[gains]\nk1 = 1e6\n[plant]\nmodel = "{free.as_posix()}"',
        name="boom",
    )
    assert main(["run", str(fast), "--out", "b"]) == 3
    res = json.loads(Path("b/results.json").read_text())
    assert res["diverged"] and res["steps"] <= 2 and res["rms_e"] is not None
    assert not Path("MUJOCO_LOG.TXT").exists()


def test_a_failing_run_is_recorded_and_retried_and_bad_files_are_rerun(tmp_path, monkeypatch):
    import lbcl_mj.studies.sweep as sw

    sc = scenario(tmp_path, "[sim]\nduration = 0.5")
    jobs = plan([sc], ["baseline"], [0, 1])
    real = sw.run_job

    def flaky(job):
        if job.seed == 1:
            raise RuntimeError("a worker lost its disk")
        return real(job)

    monkeypatch.setattr(sw, "run_job", flaky)
    counts = sweep(jobs, tmp_path / "o", workers=1, progress=None)
    assert (counts.ran, counts.failed) == (1, 1)
    failed = json.loads(jobs[1].path(tmp_path / "o", failed=True).read_text())
    assert failed["error"] == "RuntimeError: a worker lost its disk"
    monkeypatch.setattr(sw, "run_job", real)
    assert sweep(jobs, tmp_path / "o", workers=1, progress=None).ran == 1  # retried
    assert not jobs[1].path(tmp_path / "o", failed=True).exists()
    no_metrics = json.dumps({"fingerprint": jobs[0].fingerprint})
    for bad in ("[1, 2, 3]", no_metrics, "{not json"):
        jobs[0].path(tmp_path / "o").write_text(bad)
        assert sweep(jobs, tmp_path / "o", workers=1, progress=None).ran == 1  # rerun
    assert len(load_results(jobs, tmp_path / "o")) == 2


def test_a_failing_run_shows_in_the_summary_and_the_exit_status(tmp_path, capsys):
    bad = tmp_path / "bad.toml"  # loads, then dies inside the run: an unreadable model at run
    bad.write_text(f'name = "bad"\n[sim]\nduration = 0.3\n[plant]\nmodel = "{MODEL}"\n')
    jobs = plan([bad], ["baseline"], [0])
    import lbcl_mj.studies.sweep as sw

    def boom(job):
        raise ValueError("exploded")

    original = sw.run_job
    sw.run_job = boom
    try:
        assert (
            main(
                [
                    "sweep",
                    str(bad),
                    "--laws",
                    "baseline",
                    "--workers",
                    "1",
                    "--out",
                    str(tmp_path / "o"),
                ]
            )
            == 5
        )
    finally:
        sw.run_job = original
    assert "Failed runs (1" in (tmp_path / "o" / "summary.md").read_text()
    assert jobs[0].path(tmp_path / "o", failed=True).exists()


def test_paper_values_only_beside_unmodified_paper_scenarios(tmp_path):
    shipped = REPO / "scenarios" / "paper" / "f1_circular.toml"
    assert unmodified_paper(plan([shipped], ["alg1"], [0])) == {"paper_f1_circular"}
    copy = tmp_path / "f1.toml"
    copy.write_text(
        shipped.read_text()
        .replace("k1 = 40.0", "k1 = 41.0")
        .replace("../../models/", (REPO / "models").as_posix() + "/")
    )
    assert unmodified_paper(plan([copy], ["alg1"], [0])) == set()


def _sweep_cmd(sc: Path, out: Path) -> list[str]:
    return [
        sys.executable,
        "-m",
        "lbcl_mj.cli",
        "sweep",
        str(sc),
        "--laws",
        "alg1,baseline",
        "--seeds",
        "0:3",
        "--workers",
        "2",
        "--out",
        str(out),
    ]


def test_ctrl_c_stops_a_pooled_sweep_at_once_and_resumes_to_the_same_summary(tmp_path):
    sc = scenario(tmp_path, "[sim]\nduration = 100.0", name="long")  # ≈ 1 s per run
    assert (
        main(
            [
                "sweep",
                str(sc),
                "--laws",
                "alg1,baseline",
                "--seeds",
                "0:3",
                "--workers",
                "2",
                "--out",
                str(tmp_path / "clean"),
            ]
        )
        == 0
    )
    out, interrupted = tmp_path / "cut", 0
    for cut in range(2):  # interrupted twice
        proc = subprocess.Popen(
            _sweep_cmd(sc, out), stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True
        )
        deadline = time.time() + 120
        while time.time() < deadline and proc.poll() is None:
            n = len(list(out.glob("runs/*/*/*/seed*.json")))
            if n >= 1 + 2 * cut:
                break
            time.sleep(0.05)
        t0 = time.perf_counter()
        proc.send_signal(signal.SIGINT)
        code, err = proc.wait(timeout=30), proc.stderr.read()
        assert time.perf_counter() - t0 < 5, "Ctrl-C took too long"
        assert code == 130 and "left; rerun the same command to resume" in err, (code, err)
        interrupted += 1
    assert interrupted == 2 and len(list(out.glob("runs/*/*/*/seed*.json"))) < 6
    assert (
        main(
            [
                "sweep",
                str(sc),
                "--laws",
                "alg1,baseline",
                "--seeds",
                "0:3",
                "--workers",
                "2",
                "--out",
                str(out),
            ]
        )
        == 0
    )
    assert (out / "summary.csv").read_text() == (tmp_path / "clean" / "summary.csv").read_text()
    assert not [p for p in out.rglob(".*") if p.is_file()]  # no temporary file left behind

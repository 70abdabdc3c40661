"""Sweeps: Dask LocalCluster = process pool bit for bit; an interrupted sweep resumes exactly."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from conftest import REPO

from lbcl_mj import ConfigError
from lbcl_mj.cli import main
from lbcl_mj.scoring.metrics import deterministic
from lbcl_mj.studies.stats import bootstrap_ci
from lbcl_mj.studies.sweep import load_results, plan, summarize, sweep

MODEL = (REPO / "models" / "paper_plant.xml").as_posix()


def scenario(tmp_path: Path, name: str, duration: float) -> Path:
    path = tmp_path / f"{name}.toml"
    path.write_text(f'name = "{name}"\n[sim]\nduration = {duration}\n[plant]\nmodel = "{MODEL}"\n')
    return path


def comparable(results):
    return {k: deterministic(r) for k, r in results.items()}


def test_dask_local_cluster_equals_process_pool(tmp_path):
    jobs = plan([scenario(tmp_path, "tiny", 3.5)], ["alg1", "baseline"], [0, 1])
    sweep(jobs, tmp_path / "pool", workers=2, progress=None)
    sweep(jobs, tmp_path / "dask", workers=2, dask="local", progress=None)
    pool, dask = load_results(jobs, tmp_path / "pool"), load_results(jobs, tmp_path / "dask")
    assert len(pool) == 4 and comparable(pool) == comparable(dask)


def test_interrupted_sweep_resumes_to_the_same_final_set(tmp_path):
    sc = scenario(tmp_path, "resume", 10.0)
    args = [str(sc), "--laws", "alg1,baseline", "--seeds", "0:4", "--workers", "1"]
    main(["sweep", *args, "--out", str(tmp_path / "clean")])
    out = tmp_path / "cut"
    proc = subprocess.Popen(
        [sys.executable, "-m", "lbcl_mj.cli", "sweep", *args, "--out", str(out)],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    deadline = time.time() + 120
    while time.time() < deadline and len(list(out.glob("runs/*/*/*/seed*.json"))) < 2:
        time.sleep(0.05)
    proc.send_signal(signal.SIGINT)
    assert proc.wait(timeout=60) != 0  # it was stopped, not finished
    partial = sorted(out.glob("runs/*/*/*/seed*.json"))
    assert 2 <= len(partial) < 8
    before = {p: p.read_bytes() for p in partial}
    assert main(["sweep", *args, "--out", str(out)]) == 0
    assert all(p.read_bytes() == b for p, b in before.items())  # finished runs were not redone
    jobs = plan([sc], ["alg1", "baseline"], [0, 1, 2, 3])
    assert comparable(load_results(jobs, out)) == comparable(load_results(jobs, tmp_path / "clean"))
    assert not [p for p in out.rglob(".*") if p.is_file()]  # no temporary file left behind


def test_changed_scenario_is_rerun_not_mixed(tmp_path):
    sc = scenario(tmp_path, "changes", 2.0)
    jobs = plan([sc], ["baseline"], [0])
    assert sweep(jobs, tmp_path / "o", workers=1, progress=None).ran == 1
    assert sweep(jobs, tmp_path / "o", workers=1, progress=None).ran == 0
    first = jobs[0].path(tmp_path / "o")
    kept = first.read_bytes()
    sc.write_text(sc.read_text() + "[gains]\nk1 = 30.0\n")
    changed = plan([sc], ["baseline"], [0])
    assert sweep(changed, tmp_path / "o", workers=1, progress=None).ran == 1
    assert changed[0].path(tmp_path / "o") != first and first.read_bytes() == kept  # kept apart


def test_summary_has_paired_improvements_and_ci(tmp_path):
    results = {}
    for s in range(6):
        for law, val in (("alg1", 1.0 + 0.1 * s), ("baseline", 2.0 + 0.1 * s)):
            results["paper_f1_circular", law, s] = {
                m: val
                for m in ("rms_e", "rms_u", "rms_f", "rms_f_offtraj", "rel_f", "rel_f_offtraj")
            } | {"diverged": False}
    rows = {
        (r["law"], r["metric"]): r for r in summarize(results, frozenset({"paper_f1_circular"}))
    }
    imp = rows["alg1", "rms_f"]["improvement"]
    expected = np.median([1 - (1.0 + 0.1 * s) / (2.0 + 0.1 * s) for s in range(6)])
    assert np.isclose(imp["median"], expected) and imp["ci95_lo"] <= imp["median"] <= imp["ci95_hi"]
    assert rows["alg1", "rms_f"]["paper"] == 0.4121  # the paper's single seed, marked
    assert summarize(results)[0]["paper"] is None  # not beside a scenario that is not the paper's


def test_bootstrap_ci_is_deterministic_and_brackets_the_median():
    v = np.random.default_rng(5).normal(size=40)
    a = bootstrap_ci(v, np.random.default_rng(0))
    b = bootstrap_ci(v, np.random.default_rng(0))
    assert a == b and a[0] < np.median(v) < a[1]


def test_bad_sweep_arguments(tmp_path):
    sc = scenario(tmp_path, "x", 1.0)
    assert main(["sweep", str(sc), "--laws", "alg9", "--out", str(tmp_path / "o")]) == 2
    with pytest.raises(ConfigError, match="used twice"):
        plan([sc, sc], ["alg1"], [0])
    assert not os.path.exists(tmp_path / "o")


def test_wilson_interval_matches_the_textbook_values():
    from lbcl_mj.studies.stats import wilson

    lo, hi = wilson(4, 10)
    assert (round(100 * lo), round(100 * hi)) == (17, 69)  # the 4/10: 17–69 %
    assert wilson(0, 10)[0] == 0.0 and wilson(10, 10)[1] == 1.0
    assert all(np.isnan(wilson(0, 0)))


def test_paired_improvement_interval_brackets_its_median_and_is_reproducible():
    from lbcl_mj.studies.stats import paired_improvement

    rng = np.random.default_rng(0)
    base = list(rng.uniform(1.0, 2.0, 20))
    vals = [0.6 * b + 0.05 * rng.normal() for b in base]
    a = paired_improvement(vals, base, np.random.default_rng(1))
    b = paired_improvement(vals, base, np.random.default_rng(1))
    assert a == b and a["lo"] <= a["median"] <= a["hi"] and 0.3 < a["median"] < 0.5


def test_set_changes_reach_every_job_and_its_fingerprint():
    from lbcl_mj.studies.sweep import plan

    plain = plan(["scenarios/arm/circular.toml"], ["alg1"], [0])
    changed = plan(["scenarios/arm/circular.toml"], ["alg1"], [0], {"gains.gamma1": 0.2})
    assert changed[0].changes == (("gains.gamma1", 0.2),) and plain[0].changes == ()
    assert changed[0].fingerprint != plain[0].fingerprint  # its own folder: resume stays exact


def test_summary_gives_counts_as_whole_numbers_and_skips_empty_rows():
    from lbcl_mj.report.summary import markdown
    from lbcl_mj.studies.sweep import EXTRA, METRICS

    stat = {"n": 4, "median": 13.5, "q25": 12.25, "q75": 14.0, "ci95_lo": 12.0, "ci95_hi": 14.0}
    rows = []
    for law in ("alg1", "baseline"):
        for metric in METRICS + EXTRA:
            r = {"scenario": "s", "law": law, "metric": metric, "diverged": 0, **stat}
            if metric == "stack_lambda_min_max":
                r["n"] = 0  # no law has it
            rows.append(r | {"improvement": None})
    text = markdown(rows)
    rank = next(line for line in text.splitlines() if line.startswith("| max rank"))
    assert rank.endswith("| 13 [12, 14] | 13 [12, 14] |")
    assert "max over the run of λmin" not in text
    assert "| improvement over baseline | – | – |" not in text

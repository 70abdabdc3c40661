"""A run's verdict says what its score means: no score, not learned, or learned (by how much)."""

from __future__ import annotations

from lbcl_mj.cli import main
from lbcl_mj.scoring.verdict import verdict

GOOD = {"diverged": False, "truth_valid": True, "tracking_failed": False, "rel_f": 0.32}


def test_each_case_has_its_verdict():
    assert verdict(GOOD) == "learned along the run: rel 0.32 of f̂ ≡ 0's error"
    assert verdict({**GOOD, "rel_f": 0.95}).startswith("not learned: along the run f̂ is within")
    assert verdict({**GOOD, "tracking_failed": True}).startswith("not learned: tracking failed")
    assert verdict({**GOOD, "truth_valid": False}).startswith("no valid score")
    assert verdict({**GOOD, "diverged": True}) == "no score: the run diverged"
    assert verdict({**GOOD, "rel_f": float("nan")}).startswith("no score")


def test_a_run_too_short_to_learn_says_not_learned(tmp_path, capsys):
    # 0.5 s: the stack starts at t_Δ = 3 s, so f̂ has barely moved from f̂ ≡ 0
    assert main(["run", "arm/circular", "--duration", "0.5", "--out", str(tmp_path / "o")]) == 0
    out = capsys.readouterr().out
    assert "verdict: not learned: along the run f̂ is within 10 % of f̂ ≡ 0" in out
    import json

    saved = json.loads((tmp_path / "o" / "results.json").read_text())
    assert saved["verdict"] == verdict(saved) and saved["verdict"].startswith("not learned")
    from lbcl_mj import api

    assert "verdict" not in api.load(tmp_path / "o").metrics  # a word, not a metric


def test_compare_names_the_laws_that_learned_nothing_near_the_data():
    from types import SimpleNamespace

    from lbcl_mj.report.compare import _not_learned

    runs = {"alg1": [{"f_band0": 0.10}], "alg2": [{"f_band0": 0.85}]}
    tuned = {"alg1": [{"f_band0": 0.11}], "alg2": [{"f_band0": 0.70}]}
    cmp = SimpleNamespace(runs=runs, tuned=tuned, tuned_only=())
    assert _not_learned(cmp, zero=0.918) == ["Algorithm 2 as published"]  # 0.85 ≥ 0.9 · 0.918
    assert _not_learned(cmp, zero=0.5) == [
        "Algorithm 2 as published",
        "Algorithm 2 tuned",
    ]
    # a comparator that runs tuned only has one run: it is named once, as tuned
    runs["rbf_cl"] = tuned["rbf_cl"] = [{"f_band0": 0.88}]
    cmp = SimpleNamespace(runs=runs, tuned=tuned, tuned_only=("rbf_cl",))
    assert _not_learned(cmp, zero=0.918) == ["Algorithm 2 as published", "RBF-CL tuned"]


def test_progress_totals_stay_put_and_a_log_gets_one_line_per_job(tmp_path, capsys, monkeypatch):
    import re

    monkeypatch.setenv("LBCL_MJ_CACHE", str(tmp_path / "cache"))  # θ* not cached: fits follow
    args = ["compare", "arm/circular", "--duration", "4", "--out", str(tmp_path / "c")]
    assert main(args) == 0
    err = capsys.readouterr().err  # not a terminal here: one line per job, no \r
    assert "\r" not in err
    totals = [int(n) for _, n in re.findall(r"^\[(\d+)/(\d+)\]", err, re.M)]
    assert len(totals) >= 10 and len(set(totals)) == 1  # the oracle fits counted from the start
    assert totals[0] == len(totals)


def test_compare_quiet_prints_the_headline_in_one_line():
    from types import SimpleNamespace

    from lbcl_mj.report.compare import headline

    runs = {
        "alg1": [{"f_band0": 0.10, "f_band0_zero": 0.9}],
        "baseline": [{"f_band0": 0.4, "f_band0_zero": 0.9}],
    }
    tuned = {"alg1": [{"f_band0": 0.11}], "baseline": [{"f_band0": 0.38}]}
    cmp = SimpleNamespace(scenario=SimpleNamespace(name="s"), runs=runs, tuned=tuned, seeds=[0])
    line = headline(cmp)
    assert "\n" not in line and "tuned" in line
    assert "Algorithm 1 0.11" in line and "Baseline 0.38" in line and "f̂ ≡ 0 0.9" in line
    untuned = headline(SimpleNamespace(scenario=cmp.scenario, runs=runs, tuned={}, seeds=[0, 1]))
    assert "as published" in untuned and "Algorithm 1 0.1," in untuned and "2 seeds" in untuned


def test_scenarios_lists_every_shipped_one_by_the_name_commands_take(capsys):
    from lbcl_mj import shipped

    assert main(["scenarios"]) == 0
    lines = capsys.readouterr().out.splitlines()
    listed = [line.split()[0] for line in lines[:-1]]
    files = sorted(shipped.scenarios().rglob("*.toml"))
    assert len(listed) == len(files) and lines[-1].startswith(f"{len(files)} scenarios")
    assert all(shipped.scenario_path(name).is_file() for name in listed)
    assert any(line.split()[:3] == ["arm/circular", "arm", "alg1"] for line in lines)


def test_compare_takes_laws_and_adds_the_baseline(tmp_path, capsys):
    args = ["compare", "arm/circular", "--laws", "alg1", "--duration", "2", "-q"]
    assert main([*args, "--out", str(tmp_path / "c")]) == 0
    line = capsys.readouterr().out.splitlines()[0]
    assert "Algorithm 1" in line and "Baseline" in line and "Algorithm 2" not in line
    assert main(["compare", "arm/circular", "--laws", "nope", "--out", str(tmp_path / "d")]) == 2

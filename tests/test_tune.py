"""The tuning protocol (studies/tune.py): its criterion and choice, a scan's result against the
runs it is made of, the [tuned] section written into a scenario file and read back, and the
re-tuning of a shipped scenario (slow)."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from conftest import ARM, PAPER, REPO

from lbcl_mj.errors import ScenarioError
from lbcl_mj.runs import run
from lbcl_mj.scenario import load_scenario
from lbcl_mj.studies import tune as tu


def test_criterion_is_the_near_data_error_relative_to_zero_and_infinite_when_not_a_score():
    m = {"f_band0": 0.2, "f_band0_zero": 0.8, "diverged": False, "truth_valid": True}
    assert tu.criterion(m) == pytest.approx(0.25)
    assert tu.criterion({**m, "diverged": True}) == math.inf
    assert tu.criterion({**m, "truth_valid": False}) == math.inf
    assert tu.criterion({**m, "f_band0": float("nan")}) == math.inf
    # f̂ blew up on the way: RMS ‖f − f̂‖ along the run above 10× f̂ ≡ 0's (the arm circle's
    # composite at c = 316: 99.5 against 1.11), however well the run ends
    along = {**m, "rms_f_reference": 1.11}
    assert tu.criterion({**along, "rms_f": 99.5}) == math.inf
    assert tu.criterion({**along, "rms_f": float("nan")}) == math.inf
    assert tu.criterion({**along, "rms_f": 11.0}) == pytest.approx(0.25)  # below 10×: scored


def test_a_gain_is_eligible_only_when_every_tuning_seed_scores():
    assert tu.grid_score([0.2, 0.4, 0.3]) == pytest.approx(0.3)
    assert tu.grid_score([0.2, math.inf, 0.3]) == math.inf  # a median would hide it
    grid = (0.1, 1.0, 10.0)
    scores = [tu.grid_score(v) for v in ([0.5, 0.5, 0.5], [0.4, 0.4, 0.4], [0.1, math.inf, 0.1])]
    assert tu.choose(scores, grid) == 1


def test_the_least_median_wins_and_a_tie_goes_to_the_published_gain():
    grid = (0.1, 1.0, 10.0)
    assert tu.choose([0.5, 0.4, 0.3], grid) == 2
    assert tu.choose([0.3, 0.4, 0.3], grid) == 0  # tie between 0.1 and 10: equally far; first
    assert tu.choose([0.3, 0.3, 0.3], grid) == 1  # every point ties: the published c = 1
    assert tu.choose([math.inf, math.inf, 0.9], grid) == 2
    assert tu.GRID[0] == 0.1 and tu.GRID[-1] == 316.0 and 1.0 in tu.GRID and len(tu.GRID) == 8
    assert not set(tu.SEEDS) & set(range(1000))  # never a reporting seed


def short(tmp_path, source, duration: float):
    text = source.read_text().replace("duration = 100.0", f"duration = {duration}")
    text = text.replace("../../models/", (REPO / "models").as_posix() + "/")
    path = tmp_path / source.name
    path.write_text(text)
    return path


def test_a_scan_chooses_each_laws_least_median_of_its_own_runs(tmp_path):
    """A small scan (3 gains × 2 seeds × 2 laws, 3 s runs): every cell is the criterion of the
    run it names, recomputed here with the law at that Γ(0); the choice is the least median."""
    path = short(tmp_path, PAPER / "f1_circular.toml", 3.0)
    grid, seeds = (0.3, 1.0, 30.0), (1000, 1001)
    tuning = tu.tune(path, ("alg1", "baseline"), workers=1, seeds=seeds, grid=grid)
    assert tuning.grid == grid and tuning.seeds == seeds and tuning.laws == ("alg1", "baseline")
    for law in tuning.laws:
        scores = [tu.grid_score(v) for v in tuning.per_seed[law]]
        assert tuning.scale[law] == grid[int(np.argmin(scores))]
    c = tuning.scale["alg1"]
    again = run(load_scenario(path, {"gains.Gamma0": c}), "alg1", 1001)[0].metrics
    assert tuning.per_seed["alg1"][grid.index(c)][1] == tu.criterion(again)  # bit for bit
    assert tuning.changes("alg1") == (("gains.Gamma0", c * 1.0),)
    assert tu.cached_tuning(load_scenario(path)) is None  # a smaller scan is never cached


def test_tuned_section_is_written_into_the_file_and_read_back(tmp_path):
    path = short(tmp_path, ARM / "circular.toml", 100.0)
    original = path.read_text()
    original = original.split("\n[tuned]")[0].rstrip("\n")  # the file without its section
    path.write_text(original + "\n")
    tuning = tu.Tuning(
        laws=("alg1", "alg2", "baseline"),
        grid=tu.GRID,
        seeds=tu.SEEDS,
        gamma0=1.0,
        per_seed={},
        scale={"alg1": 10.0, "alg2": 31.6, "baseline": 3.16},
    )
    tu.write_tuned(path, tuning)
    text = path.read_text()
    assert text.startswith(original) and text.count("[tuned]") == 1
    sc = load_scenario(path)
    assert sc.tuned.laws == ["alg1", "alg2", "baseline"] and sc.tuned.scale == [10, 31.6, 3.16]
    found = tu.from_scenario(sc, ("alg1", "baseline"))
    assert found is not None and found.scale == tuning.scale and found.source == "scenario"
    tu.write_tuned(path, dataclasses.replace(tuning, scale={**tuning.scale, "alg1": 1.0}))
    text = path.read_text()
    assert text.startswith(original) and text.count("[tuned]") == 1
    assert load_scenario(path).tuned.scale == [1.0, 31.6, 3.16]
    assert tu.tuned_for(load_scenario(path), ("alg1", "alg2", "baseline")).scale["alg1"] == 1.0
    assert tu.from_scenario(load_scenario(path), ("alg1", "some_other_law")) is None


@pytest.mark.parametrize(
    ("section", "key"),
    [
        ('laws = ["alg1"]\nscale = [1.0, 2.0]', "tuned.scale"),
        ('laws = ["nope"]\nscale = [1.0]', "tuned.laws"),
        ('laws = ["alg1"]\nscale = [0.0]', "tuned.scale"),
    ],
)
def test_a_bad_tuned_section_is_refused_naming_the_key(tmp_path, section, key):
    path = short(tmp_path, PAPER / "f1_circular.toml", 100.0)
    text = path.read_text().split("\n[tuned]")[0]
    path.write_text(text + "\n[tuned]\nprotocol = 1\n" + section + "\n")
    with pytest.raises(ScenarioError, match=key.replace(".", r"\.")):
        load_scenario(path)


UNTUNED = {"scaled/panda7dof"}  # tuned on its first comparison (docs/usage.md, "tune")


def test_the_shipped_scenarios_carry_their_tuning():
    """Every control scenario that ships is tuned (``lbcl-mj tune --write``) for every law
    that can run on its plant, so a comparison of it never scans on its first run — but the
    one named in :data:`UNTUNED`, whose scan was not run for this release."""
    from lbcl_mj.sim import applicable_laws

    for path in sorted((REPO / "scenarios").rglob("*.toml")):
        if path.parent.name == "regression":
            continue  # the regression setting of Sec. II has no closed loop to tune
        sc = load_scenario(path)
        if f"{path.parent.name}/{path.stem}" in UNTUNED:
            assert sc.tuned.protocol == 0, path  # so the list cannot go stale
            continue
        assert sc.tuned.protocol == tu.PROTOCOL, path
        assert tu.from_scenario(sc, applicable_laws(sc)) is not None, path


@pytest.mark.slow
def test_retuning_the_main_job_chooses_the_gains_its_file_carries():
    path = ARM / "circular.toml"
    sc = load_scenario(path)
    tuning = tu.tune(path, tuple(sc.tuned.laws), use_cache=False)
    assert [tuning.scale[law] for law in sc.tuned.laws] == sc.tuned.scale

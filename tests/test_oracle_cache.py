"""θ*'s cache: a cached θ* is the fresh fit's, bit for bit; what θ* depends on misses it."""

from __future__ import annotations

import dataclasses

import numpy as np
from conftest import changed, paper_scenario

from lbcl_mj.identify.oracle import oracle_for
from lbcl_mj.runs import run
from lbcl_mj.sim import build
from lbcl_mj.studies.oracle import LAWS, cache_root, oracle_key, scenario_oracle


def small(**sections):
    """A 4 s paper scenario with a small oracle sample (the fit takes a fraction of a second)."""
    oracle = {
        "omega_points": 150,
        "trajectory_points": 100,
        "restarts": 2,
        **sections.pop("oracle", {}),
    }
    return paper_scenario("f1_circular", 4.0, oracle=oracle, **sections)


def test_cached_theta_star_equals_a_fresh_fit():
    sc = small()
    setup = build(sc)
    warm = {law: run(sc, law, sc.seed)[0].theta_final for law in LAWS}
    first, hit_first = scenario_oracle(sc, setup)  # no warm starts given: it runs them itself
    again, hit_again = scenario_oracle(sc, setup, warm)
    fresh = oracle_for(setup, [warm[law] for law in LAWS])
    setup.plant.close()
    assert not hit_first and hit_again
    assert (cache_root() / "oracle" / f"{oracle_key(sc)}.npz").is_file()
    np.testing.assert_array_equal(again.theta, fresh.theta)
    np.testing.assert_array_equal(first.theta, fresh.theta)
    assert again.cost == fresh.cost and again.costs == fresh.costs


def test_what_theta_star_depends_on_changes_the_key_and_nothing_else_does():
    sc = small()
    key = oracle_key(sc)
    renamed = dataclasses.replace(sc, name="other_name", description="other words", law="alg2")
    assert oracle_key(renamed) == key  # not the name, the description or the law
    for other in (
        small(oracle={"sigma": 1e-5}),
        small(gains={"k1": 3.0}),
        changed(sc, 5.0),
        dataclasses.replace(sc, seed=sc.seed + 1),
    ):
        assert oracle_key(other) != key


def test_a_changed_scenario_misses_the_cache_and_fits_again():
    sc = small(oracle={"sigma": 2e-6})
    setup = build(sc)
    scenario_oracle(sc, setup)
    setup.plant.close()
    other = small(oracle={"sigma": 3e-6})
    setup = build(other)
    fit, hit = scenario_oracle(other, setup)
    setup.plant.close()
    assert not hit and fit.sigma == 3e-6


def test_an_unreadable_cache_file_is_fitted_again_not_trusted(tmp_path, monkeypatch):
    monkeypatch.setenv("LBCL_MJ_CACHE", str(tmp_path))
    sc = small(oracle={"sigma": 4e-6})
    path = tmp_path / "oracle" / f"{oracle_key(sc)}.npz"
    path.parent.mkdir(parents=True)
    path.write_bytes(b"not an npz")
    setup = build(sc)
    fit, hit = scenario_oracle(sc, setup)
    setup.plant.close()
    assert not hit and np.all(np.isfinite(fit.theta))
    assert scenario_oracle(sc, build(sc))[1]  # rewritten: now a hit


def test_a_truncated_or_empty_cache_entry_is_refitted_with_a_note(tmp_path, monkeypatch, capsys):
    monkeypatch.setenv("LBCL_MJ_CACHE", str(tmp_path))
    sc = small(oracle={"sigma": 5e-6})
    with build(sc) as setup:
        good, _ = scenario_oracle(sc, setup)
    path = tmp_path / "oracle" / f"{oracle_key(sc)}.npz"
    for damage in (path.read_bytes()[:100], b""):  # a truncated zip; 0 bytes
        path.write_bytes(damage)
        with build(sc) as setup:
            fit, hit = scenario_oracle(sc, setup)
        assert not hit and "does not load" in capsys.readouterr().err
        np.testing.assert_array_equal(fit.theta, good.theta)


def test_an_unwritable_cache_location_costs_no_result(tmp_path, monkeypatch, capsys):
    blocker = tmp_path / "a_file"
    blocker.write_text("not a folder")
    monkeypatch.setenv("LBCL_MJ_CACHE", str(blocker))  # a file where the folder should be
    sc = small(oracle={"sigma": 6e-6})
    with build(sc) as setup:
        fit, hit = scenario_oracle(sc, setup)
    assert not hit and np.all(np.isfinite(fit.theta))
    assert "θ* not cached" in capsys.readouterr().err and blocker.read_text() == "not a folder"


def test_the_fingerprint_sees_a_seventh_digit_of_the_model(tmp_path):
    from conftest import REPO

    from lbcl_mj.scenario import load_scenario
    from lbcl_mj.scenario.fingerprint import fingerprint

    for name in ("scene_arm2dof.xml", "arm2dof.xml"):
        (tmp_path / name).write_text((REPO / "models" / name).read_text())
    text = (REPO / "scenarios" / "arm" / "circular.toml").read_text()
    (tmp_path / "s.toml").write_text(text.replace("../../models/", ""))
    before = fingerprint(load_scenario(tmp_path / "s.toml"))
    arm = tmp_path / "arm2dof.xml"
    arm.write_text(arm.read_text().replace('mass="1.2"', 'mass="1.20000012"'))
    assert fingerprint(load_scenario(tmp_path / "s.toml")) != before


def test_a_key_at_its_default_leaves_the_fingerprint_as_it_was():
    """The fingerprint leaves out the values at their schema defaults: a scenario that states
    one of them explicitly — as every file does once the schema grows a key — keeps it."""
    from conftest import REPO

    from lbcl_mj.scenario import load_scenario
    from lbcl_mj.scenario.fingerprint import fingerprint

    path = REPO / "scenarios" / "arm" / "circular.toml"
    plain = fingerprint(load_scenario(path))
    assert fingerprint(load_scenario(path, {"stack.acceleration": "observer"})) == plain
    assert fingerprint(load_scenario(path, {"stack.acceleration": "exact"})) != plain

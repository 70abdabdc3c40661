"""The API's boundary (reliability class 3): every public function validates its arguments and
raises the project's own error, one message naming the argument (and, for files, the file) —
never a raw TypeError, KeyError, JSONDecodeError or BadZipFile from inside."""

from __future__ import annotations

import numpy as np
import pytest

import lbcl_mj
from lbcl_mj.errors import ConfigError

SHORT = {"sim.duration": 0.5}


@pytest.mark.parametrize("changes", [["sim.duration"], "sim.duration=1", {1: 2}, {"": 1}])
def test_changes_of_the_wrong_form_are_named(changes):
    with pytest.raises(ConfigError, match="changes"):
        lbcl_mj.run("arm/circular", changes=changes)


@pytest.mark.parametrize("seed", [-1, 1.5, "3", True])
def test_a_bad_seed_is_named(seed):
    with pytest.raises(ConfigError, match="seed"):
        lbcl_mj.run("arm/circular", seed=seed, changes=SHORT)


def test_a_non_finite_theta0_and_no_seeds_are_refused():
    rho = lbcl_mj.run("arm/circular", changes=SHORT).theta0.size
    with pytest.raises(ConfigError, match="theta0"):
        lbcl_mj.run("arm/circular", theta0=np.full(rho, np.nan), changes=SHORT)
    with pytest.raises(ConfigError, match="seeds"):
        lbcl_mj.compare("arm/circular", seeds=[], changes=SHORT)


def test_a_damaged_run_folder_is_named_on_load(tmp_path):
    out = lbcl_mj.run("arm/circular", changes=SHORT).save(tmp_path / "r")
    assert lbcl_mj.load(out).law == "alg1"
    series = (out / "series.npz").read_bytes()
    (out / "series.npz").write_bytes(series[: len(series) // 2])  # truncated
    with pytest.raises(ConfigError, match="a run's files do not read"):
        lbcl_mj.load(out)
    (out / "series.npz").write_bytes(series)
    (out / "results.json").write_text('{"law": ')  # damaged
    with pytest.raises(ConfigError, match=r"not a readable results\.json"):
        lbcl_mj.load(out)

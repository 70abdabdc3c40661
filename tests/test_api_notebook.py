"""The API in a notebook: a comparison's repr is one line and its HTML a small table, and
``seeds=K`` means seeds 0 … K − 1 as on the CLI."""

from __future__ import annotations

import pytest

import lbcl_mj
from lbcl_mj.api import _seeds
from lbcl_mj.errors import ConfigError


def test_seeds_as_an_int_mean_a_range_and_bad_ones_are_named():
    assert _seeds(3) == [0, 1, 2] and _seeds([4, 7]) == [4, 7] and _seeds(range(2)) == [0, 1]
    for bad in (0, -1, True, 2.5, [], [1, -2], ["a"]):
        with pytest.raises(ConfigError, match="seeds"):
            _seeds(bad)


@pytest.fixture(scope="module")
def small():
    return lbcl_mj.compare(
        "arm/circular", seeds=1, workers=1, laws=["alg1"], changes={"sim.duration": 4.0}
    )


def test_a_comparison_shows_itself_in_one_line_and_a_small_table(small):
    c = small
    text = repr(c)
    assert text.startswith("Comparison(arm_circular: 2 laws × 1 seed;") and len(text) < 2000
    html = c._repr_html_()
    assert "<table" in html and "f_band0" in html and len(html) < 5000


def test_a_saved_comparison_loads_back_as_a_comparison_with_its_series(small, tmp_path):
    """``load`` of a compare folder gives a Comparison: the same runs and series (with their
    units in results.json), its report the saved one, its figures the same pixels."""
    import json

    import matplotlib.image as mpimg
    import numpy as np

    out = small.save(tmp_path / "c", record=False)
    back = lbcl_mj.load(out)
    assert isinstance(back, lbcl_mj.Comparison) and back.study.laws == small.study.laws
    for law, s in small.study.series.items():
        assert set(back.study.series[law]) == set(s)
        assert all(
            np.array_equal(back.study.series[law][k], v, equal_nan=True) for k, v in s.items()
        )
    units = json.loads((out / "results.json").read_text())["series_units"]
    assert units["f_hat"] == "rad/s²" and units["tau"] == "N m"
    assert (out / "report.md").read_text().startswith(back.report().rstrip("\n"))
    again = back.figures(tmp_path / "again")
    assert sorted(p.name for p in again) == sorted(p.name for p in out.glob("*.png"))
    for p in again:
        assert np.array_equal(mpimg.imread(p), mpimg.imread(out / p.name)), p.name

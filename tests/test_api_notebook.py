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


def test_a_comparison_shows_itself_in_one_line_and_a_small_table():
    c = lbcl_mj.compare(
        "arm/circular", seeds=1, workers=1, laws=["alg1"], changes={"sim.duration": 4.0}
    )
    text = repr(c)
    assert text.startswith("Comparison(arm_circular: 2 laws × 1 seed;") and len(text) < 2000
    html = c._repr_html_()
    assert "<table" in html and "f_band0" in html and len(html) < 5000

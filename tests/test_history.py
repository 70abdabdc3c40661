"""History stack: recorded from t_Δ on, sliding window, snapshot refreshed every k samples."""

from __future__ import annotations

import numpy as np
import pytest

from lbcl_mj import ConfigError
from lbcl_mj.history import HistoryStack


def sample(i: int):
    return np.full(4, float(i)), np.full(2, i + 0.5), np.full(2, i + 0.25), np.zeros(2)


def test_snapshot_refreshes_every_k_samples_and_slides():
    h = HistoryStack(4, 2, 3, window=4, refresh=2, t_delta=3.0)
    assert not h.accepts(2.99) and h.accepts(3.0)
    sizes = []
    for i in range(9):
        refreshed = h.record(*sample(i), None)
        assert refreshed == ((i + 1) % 2 == 0)
        sizes.append(len(h))
    assert sizes == [0, 2, 2, 4, 4, 4, 4, 4, 4]
    np.testing.assert_array_equal(h.snapshot["X"][:, 0], [4.0, 5.0, 6.0, 7.0])  # oldest first
    np.testing.assert_array_equal(h.snapshot["u"][:, 0], [4.5, 5.5, 6.5, 7.5])


def test_snapshot_is_a_copy():
    h = HistoryStack(4, 2, 3, window=2, refresh=1, t_delta=0.0)
    h.record(*sample(1), None)
    snap = h.snapshot["X"].copy()
    h.record(*sample(2), None)
    h.record(*sample(3), None)
    assert snap[0, 0] == 1.0


@pytest.mark.parametrize(
    ("window", "refresh", "t_delta"), [(0, 5, 3.0), (200, 0, 3.0), (200, 5, -1.0)]
)
def test_impossible_settings_are_refused(window, refresh, t_delta):
    with pytest.raises(ConfigError):
        HistoryStack(4, 2, 3, window, refresh, t_delta)

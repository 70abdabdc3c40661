"""History stack: one ring buffer; sliding window, snapshot refreshed every k samples."""

from __future__ import annotations

import numpy as np
import pytest

from lbcl_mj import ConfigError
from lbcl_mj.stack.history import after_t_delta, new_stack, snapshot, stack_record


def test_snapshot_refreshes_every_k_samples_and_slides_oldest_first():
    stack = new_stack(window=4, refresh=2, width=3)
    sizes, refreshed = [], []
    for i in range(9):
        refreshed.append(stack_record(stack, np.full(3, float(i)), 2))
        sizes.append(len(snapshot(stack)))
    assert refreshed == [(i + 1) % 2 == 0 for i in range(9)]
    assert sizes == [0, 2, 2, 4, 4, 4, 4, 4, 4]
    np.testing.assert_array_equal(snapshot(stack)[:, 0], [4.0, 5.0, 6.0, 7.0])  # not sample 8 yet


def test_snapshot_does_not_follow_the_ring_between_refreshes():
    """Samples written after a refresh overwrite ring rows the snapshot came from; the laws
    must keep reading the values of the last refresh (the snapshot is not a view of the ring)."""
    stack = new_stack(window=2, refresh=3, width=1)
    for i in (1.0, 2.0, 3.0):
        stack_record(stack, np.array([i]), 3)
    seen = snapshot(stack)  # a view of the stack's own snapshot rows: [2, 3]
    for i in (4.0, 5.0):  # both ring rows overwritten, no refresh yet
        stack_record(stack, np.array([i]), 3)
    np.testing.assert_array_equal(seen[:, 0], [2.0, 3.0])
    np.testing.assert_array_equal(stack.ring[:, 0], [5.0, 4.0])
    stack_record(stack, np.array([6.0]), 3)
    np.testing.assert_array_equal(snapshot(stack)[:, 0], [5.0, 6.0])


def test_after_t_delta_is_inclusive_up_to_round_off_on_floats_and_arrays():
    t = np.arange(400) * 0.01  # t_k = k·dt: 3.0 is 299·0.01 + 0.01, not exactly 3.0
    first = int(np.argmax(after_t_delta(t, 3.0)))
    assert first == 300 and after_t_delta(float(t[300]), 3.0) and not after_t_delta(2.99, 3.0)


@pytest.mark.parametrize(("window", "refresh"), [(0, 5), (200, 0)])
def test_impossible_settings_are_refused(window, refresh):
    with pytest.raises(ConfigError):
        new_stack(window, refresh, 4)

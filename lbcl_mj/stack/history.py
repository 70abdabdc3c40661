"""History stack of the CL laws (Sec. IV.A, Sec. VI): the one ring buffer of the project.

A sample is one row of numbers (the control loop's layout is ``stack/layout.py``'s: [X_i, u_i, Δ̂_i,
Φ̃(X_i, θ̂)] and, with ``stack.reevaluate = false``, vec Φ̃′(X_i, θ̂); the regression setting
stores [x_i, y_i]).
Samples go into a sliding window of the last ``window`` rows; the stack the laws read is a
snapshot of that window, oldest first, refreshed every ``refresh`` new samples (paper: window
200 = 2 s, refresh 5 = 0.05 s) — the ``"window"`` policy. The ``"maxmin"`` policy (stack/maxmin.py)
keeps ``window`` samples chosen for their excitation instead, offered the new ones at each
refresh. The control loop records only after the observer has settled,
t ≥ t_Δ (:func:`after_t_delta`, the one definition of "after t_Δ").

Decision D5 (in the control step): by default the laws re-evaluate Φ(X_i, θ̂) and Φ′(X_i, θ̂)
at the current θ̂ every control step ("dynamically reconstructing the history stack"); with
``reevaluate = false`` the values stored with each sample are used instead.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from lbcl_mj._jit import jit
from lbcl_mj.errors import ConfigError

Array = np.ndarray
COUNT, NEXT, SINCE, N_SNAP, DUE = range(5)  # indices into Stack.counters (DUE: stack/maxmin.py)
POLICIES = ("window", "maxmin")  # stack.policy; compiled code takes the index
WINDOW, MAXMIN = range(2)
T_TOL = 1e-9  # t_k = k·dt is compared with t_Δ up to this round-off [s]


class Stack(NamedTuple):
    """The window (ring buffer), the snapshot the laws read, and the counters."""

    ring: Array  # (window, width) rows in write order
    snap: Array  # (window, width): the first counters[N_SNAP] rows are the stack, oldest first
    counters: Array  # int64: samples in the window, next write row, since refresh, snapshot N,
    # and a refresh due for a policy run outside the step (maxmin)


def new_stack(window: int, refresh: int, width: int) -> Stack:
    """An empty stack of ``window`` rows of ``width`` numbers (``refresh`` is only checked)."""
    if window < 1 or refresh < 1:
        raise ConfigError(f"history stack: window and refresh must be ≥ 1, got {window}, {refresh}")
    return Stack(np.zeros((window, width)), np.zeros((window, width)), np.zeros(5, np.int64))


@jit
def after_t_delta(t, t_delta):
    """True once the observer has settled, t ≥ t_Δ (a float, or an array of times)."""
    return t >= t_delta - T_TOL


@jit
def stack_append(stack: Stack, row: Array, refresh: int) -> bool:
    """Append ``row`` to the window; True when ``refresh`` samples have come since the last
    refresh (the caller refreshes the snapshot: :func:`window_snapshot`, or stack/maxmin.py)."""
    ring, c = stack.ring, stack.counters
    W = ring.shape[0]
    ring[c[NEXT]] = row
    c[NEXT] = (c[NEXT] + 1) % W
    c[COUNT] = min(c[COUNT] + 1, W)
    c[SINCE] += 1
    if c[SINCE] < refresh:
        return False
    c[SINCE] = 0
    return True


@jit
def window_snapshot(stack: Stack) -> None:
    """The window policy (the paper's): the snapshot is the window, oldest first."""
    ring, snap, c = stack.ring, stack.snap, stack.counters
    W, n = ring.shape[0], c[COUNT]
    start = (c[NEXT] - n) % W  # the oldest row; the rows wrap around the ring's end at most once
    first = min(n, W - start)
    snap[:first] = ring[start : start + first]
    snap[first:n] = ring[: n - first]
    c[N_SNAP] = n


@jit
def stack_record(stack: Stack, row: Array, refresh: int) -> bool:
    """Append ``row`` to the window; every ``refresh`` samples copy the window into the
    snapshot, oldest first. Returns True when the snapshot was refreshed."""
    if not stack_append(stack, row, refresh):
        return False
    window_snapshot(stack)
    return True


def snapshot(stack: Stack) -> Array:
    """The rows the laws currently read (a view), oldest first."""
    return stack.snap[: stack.counters[N_SNAP]]

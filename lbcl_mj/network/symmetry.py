"""The network's weight-space symmetries, and a distance in weight space that respects them.

Permuting the hidden units of a layer (the columns of v_{j−1} with the rows of v_j) leaves
Φ(X, θ) unchanged, and for an odd activation (tanh) so does flipping a unit's sign (its column
of v_{j−1}, bias included, and its row of v_j). θ* is therefore not unique, and ‖θ̂ − θ*‖ can be
large for two networks that compute the same function. :func:`align` maps θ̂ onto the
representative closest to a reference θ*: layer by layer from the input, an exact linear
assignment (the Hungarian method, ``scipy.optimize.linear_sum_assignment``) of θ̂'s units to
θ*'s by the distance of their weights, the sign of each pair chosen to fit best (details in
:func:`align`). Not a search over the 2^w·w! combinations per layer.
The identification measures of the reports are function-space distances
(``identify/bands.py``); this aligned weight distance is kept in ``results.json`` only.
"""

from __future__ import annotations

import numpy as np

Array = np.ndarray
ODD = ("tanh",)  # activations with σ(−y) = −σ(y): sign flips are symmetries too


def permute(net, theta: Array, layer: int, order: Array, signs: Array) -> Array:
    """θ with hidden layer ``layer`` (1..k) reordered (unit i ← unit order[i]) and unit i's
    sign multiplied by signs[i]; Φ is unchanged (for sign flips, if σ is odd)."""
    v = net.unflatten(theta)
    v = [m.copy() for m in v]
    v[layer - 1] = v[layer - 1][:, order] * signs  # incoming weights, bias row included
    v[layer][:-1] = v[layer][order] * signs[:, None]  # outgoing weights; the bias row stays
    return net.flatten(v)


def _assign(net, theta: Array, reference: Array, layer: int, outgoing: bool) -> Array:
    """θ with hidden layer ``layer``'s units matched to ``reference``'s by an exact linear
    assignment: the cost of unit i → j is ‖in_i ∓ in*_j‖² (+ ‖out_i ∓ out*_j‖² with
    ``outgoing``), the sign (for odd σ) whichever fits better."""
    signed = net.activation.name in ODD
    v, r = net.unflatten(theta), net.unflatten(reference)
    plus = ((v[layer - 1][:, :, None] - r[layer - 1][:, None, :]) ** 2).sum(0)
    minus = ((v[layer - 1][:, :, None] + r[layer - 1][:, None, :]) ** 2).sum(0)
    if outgoing:
        a, b = v[layer][:-1], r[layer][:-1]  # (units, next): rows of the next layer's input
        plus += ((a[:, None, :] - b[None, :, :]) ** 2).sum(2)
        minus += ((a[:, None, :] + b[None, :, :]) ** 2).sum(2)
    cost = np.minimum(plus, minus) if signed else plus
    from scipy.optimize import linear_sum_assignment  # here: scipy.optimize takes 0.3 s to import

    rows, cols = linear_sum_assignment(cost)
    order = np.empty(len(cols), dtype=int)
    order[cols] = rows  # reference unit j gets θ's unit order[j]
    units = np.arange(len(order))
    signs = np.where(signed & (minus[order, units] < plus[order, units]), -1.0, 1.0)
    return permute(net, theta, layer, order, signs)


def align(net, theta: Array, reference: Array, passes: int = 20) -> Array:
    """θ mapped by the network's symmetries onto a representative near ``reference``.

    Two starts, each refined by exact per-layer assignments of incoming and outgoing weights
    (every step is an exact assignment given the other layers, so the distance never grows):
    θ as it is (so the result is never farther than θ itself), and θ after one pass from the
    input by incoming weights alone (which recovers a permuted and sign-flipped copy of the
    reference exactly). The nearer result is returned.
    """
    layers = range(1, len(net.widths) + 1)
    greedy = np.array(theta, dtype=float)
    for layer in layers:
        greedy = _assign(net, greedy, reference, layer, outgoing=False)
    best = []
    for start in (np.array(theta, dtype=float), greedy):
        out, dist = start, np.linalg.norm(start - reference)
        for _ in range(passes):
            for layer in layers:
                out = _assign(net, out, reference, layer, outgoing=True)
            new = np.linalg.norm(out - reference)
            if not new < dist * (1 - 1e-12):
                break
            dist = new
        best.append((np.linalg.norm(out - reference), out))
    return min(best, key=lambda b: b[0])[1]


def aligned_distance(net, theta: Array, reference: Array) -> float:
    """‖align(θ, θ*) − θ*‖: the weight distance with the symmetries taken out."""
    return float(np.linalg.norm(align(net, theta, reference) - reference))

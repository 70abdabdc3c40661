"""Errors by distance from the data: the distance, the binning, the counts, the means."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import paper_scenario

from lbcl_mj.identify.bands import band_metrics, band_set, distances, labels
from lbcl_mj.runs import run


def test_distance_is_to_the_nearest_visited_state_in_half_widths():
    visited = np.array([[0.0, 0.0], [1.0, 1.0]])
    points = np.array([[0.1, 0.0], [0.9, 1.0], [0.5, 0.5]])
    d = distances(points, visited, center=np.zeros(2), halfwidth=np.array([0.5, 1.0]))
    np.testing.assert_allclose(d, [0.2, 0.2, np.hypot(1.0, 0.5)])  # (0.1 / 0.5, 0 / 1) …


def _curve(rng) -> np.ndarray:
    """10 000 states along a closed curve, as a run visits them (the tree's many leaves)."""
    t = np.linspace(0.0, 100.0, 10_000)[:, None]
    return np.hstack([np.sin(t), np.cos(1.3 * t), 0.5 * np.sin(2 * t), np.cos(t)]) + rng.normal(
        scale=0.01, size=(len(t), 4)
    )


@pytest.mark.parametrize("kind", ["cloud", "curve"])
def test_distance_equals_the_brute_force_minimum_and_skips_states_that_are_not_finite(kind):
    rng = np.random.default_rng(4)
    points = rng.uniform(-1, 1, (300, 4))
    visited = rng.uniform(-0.5, 0.5, (900, 4)) if kind == "cloud" else _curve(rng)
    center, half = rng.uniform(-0.1, 0.1, 4), rng.uniform(0.5, 2.0, 4)
    scaled = lambda x: (x - center) / half  # noqa: E731
    brute = np.linalg.norm(scaled(points)[:, None, :] - scaled(visited)[None], axis=2).min(1)
    np.testing.assert_allclose(distances(points, visited, center, half), brute, rtol=1e-12)
    broken = np.vstack([visited, [np.nan, 0.0, 0.0, 0.0]])
    np.testing.assert_allclose(distances(points, broken, center, half), brute, rtol=1e-12)
    assert np.all(np.isinf(distances(points, broken[-1:], center, half)))


def test_points_fall_in_their_band_and_the_means_are_per_band():
    rng = np.random.default_rng(0)
    lo, hi = -np.ones(2), np.ones(2)
    visited = rng.uniform(-0.2, 0.2, (300, 2))
    bands = band_set(
        visited,
        lo,
        hi,
        lambda X: X[:, :1] * 0 + 1.0,
        uniform=400,
        near=200,
        edges=(0.1, 0.3, 0.6),
        seed=1,
    )
    edges = np.array([0.0, 0.1, 0.3, 0.6, np.inf])
    for i in range(4):
        d = bands.distance[bands.band == i]
        assert np.all((d > edges[i]) | (i == 0)) and np.all(d <= edges[i + 1])
    assert np.all(lo <= bands.X) and np.all(hi >= bands.X) and len(bands.X) == 600
    m = band_metrics(bands, np.zeros((600, 1)))
    assert sum(m[f"f_band{i}_count"] for i in range(4)) == 600
    assert all(m[f"f_band{i}"] == 1.0 == m[f"f_band{i}_zero"] for i in range(4))
    assert labels((0.1, 0.3, 0.6)) == ["≤ 0.1", "0.1–0.3", "0.3–0.6", "> 0.6"]


def test_every_run_reports_band_errors_with_enough_near_points_and_learning_near_the_data():
    sc = paper_scenario("f1_circular", 20.0)
    m = run(sc, "alg1", 0)[0].metrics
    assert m["f_band0_count"] >= 50 and m["f_band1_count"] >= 50
    counts = sum(m[f"f_band{i}_count"] for i in range(4))
    assert counts == sc.metrics.band_points + sc.metrics.band_near_points
    assert m["f_band0"] < m["f_band3"]  # learned where it has data, not far from it
    assert m["f_band0"] < m["f_band0_zero"]

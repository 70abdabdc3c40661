"""Figures and report cells a reader does not misread: f̂ keeps its hat, coincident curves are
said, λ_e and Γ's bounds are drawn, undefined cells read "n/a" and zero has no sign."""

from __future__ import annotations

import math
import warnings

import matplotlib.pyplot as plt
import numpy as np
import pytest

from lbcl_mj.report.cells import number, percent
from lbcl_mj.report.figures import compare_figures
from lbcl_mj.report.plotting import COINCIDE, coincident

K, N = 200, 2  # control steps, joints


def series(rng: np.random.Generator, law: str) -> dict[str, np.ndarray]:
    t = np.arange(K) * 0.01
    shared = np.sin(t)[:, None] * np.ones(N)  # u and τ: the same for every law
    return {
        "t": t,
        "q": rng.normal(size=(K, N)),
        "e": rng.normal(size=(K, N)),
        "u": shared,
        "tau": 2 * shared,
        "f": rng.normal(size=(K, N)),
        "f_hat": rng.normal(size=(K, N)),
        "f_off_err": rng.random(K),
        "theta_norm": rng.random(K),
        "theta_layer_norm": rng.random((K, 3)),
        "stack_lambda_min": np.full(K, np.nan) if law == "baseline" else rng.random(K) + 1e-3,
        "gamma_eig_min": rng.random(K) + 0.5,
        "gamma_eig_max": rng.random(K) + 2,
    }


@pytest.fixture(scope="module")
def figures():
    rng = np.random.default_rng(0)
    runs = {law: series(rng, law) for law in ("alg1", "alg2", "baseline")}
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no All-NaN or other warnings while drawing
        made = compare_figures(runs, "test", lambda_e=0.05, gamma_bounds=(0.1, 10.0))
    yield made
    for fig in made.values():
        plt.close(fig)


def texts(fig) -> list[str]:
    out = [fig._suptitle.get_text()] if fig._suptitle else []
    for ax in fig.axes:
        out += [ax.get_ylabel(), ax.get_title("left"), ax.get_title("right")]
        if ax.get_legend():
            out += [t.get_text() for t in ax.get_legend().get_texts()]
    return out


def test_f_hat_keeps_its_hat_in_labels(figures):
    labels = [ax.get_ylabel() for ax in figures["f_vs_fhat"].axes]
    assert all(r"\hat{f}" in s for s in labels) and len(labels) == N
    errors = [ax.get_ylabel() for ax in figures["function_error"].axes]
    assert r"\|f - \hat{f}\|" in errors[0] and "mean over" in errors[1] and "e_{OT}" in errors[1]


def test_the_input_shows_the_baseline_and_each_laws_difference_to_it(figures):
    axes = figures["input"].axes  # 2 × 2: u, ‖u − u_baseline‖; τ, ‖τ − τ_baseline‖
    assert len(axes) == 4
    assert all("Baseline" in ax.get_ylabel() for ax in axes)
    joints, diffs = axes[0::2], axes[1::2]
    for ax in joints:  # one line per joint, each its own colour, named in a legend
        assert len(ax.get_lines()) == N and ax.get_legend() is not None
        assert len({tuple(line.get_color()) for line in ax.get_lines()}) == N
    assert all("‖" in ax.get_ylabel() for ax in diffs)
    assert all("coincide" in ax.get_title("left") for ax in diffs)  # u, τ alike for every law
    assert all(len(ax.get_lines()) == 2 for ax in diffs)  # Algorithm 1 and 2 against it
    assert all(ax.get_legend() is not None for ax in diffs)
    width, _ = figures["input"].get_size_inches()
    assert width <= 13  # the report's width, as the other figures
    assert not any("coincide" in ax.get_title("left") for ax in figures["tracking_error"].axes)


def test_the_theta_legend_sits_in_the_spare_panel_not_over_a_curve(figures):
    fig = figures["theta_norm"]
    holders = [ax for ax in fig.axes if ax.get_visible() and not ax.axison]
    assert len(holders) == 1 and holders[0].get_legend() is not None
    names = [t.get_text() for t in holders[0].get_legend().get_texts()]
    assert names == ["Algorithm 1", "Algorithm 2", "Baseline"]
    assert all(ax.get_legend() is None for ax in fig.axes if ax.axison)


def test_the_function_error_has_zero_and_best_fit_lines():
    rng = np.random.default_rng(1)
    runs = {law: series(rng, law) for law in ("alg1", "baseline")}
    floors = {"on": 0.3, "off": 0.4, "off_zero": 0.9}
    fig = compare_figures(runs, "t", 0.05, (0.1, 10.0), floors)["function_error"]
    for ax in fig.axes:
        names = [t.get_text() for t in ax.get_legend().get_texts()]
        assert any(r"\equiv 0" in n for n in names) and any("best fit" in n for n in names)
    plt.close("all")


def test_a_start_up_spike_of_the_true_f_is_clipped_and_said():
    rng = np.random.default_rng(2)
    runs = {law: series(rng, law) for law in ("alg1", "baseline")}
    for s in runs.values():
        s["f"][:50] *= 1e3  # a transient in f alone
    fig = compare_figures(runs, "t", 0.05, (0.1, 10.0))["f_vs_fhat"]
    assert all("clipped" in ax.get_title("left") for ax in fig.axes)
    assert all(ax.get_ylim()[1] < 100 for ax in fig.axes)
    plt.close("all")


def test_nonpositive_lambda_min_is_said_not_dropped_silently():
    rng = np.random.default_rng(3)
    runs = {law: series(rng, law) for law in ("alg1", "baseline")}
    runs["alg1"]["stack_lambda_min"][:100] = 0.0
    runs["alg2"] = series(rng, "alg2")
    runs["alg2"]["stack_lambda_min"][:20] = -1e-16
    fig = compare_figures(runs, "t", 0.05, (0.1, 10.0))["excitation"]
    said = fig.axes[0].get_title("left")
    assert "λmin ≤ 0 (a rank-deficient stack" in said  # per law, each its own share
    assert "Algorithm 1 50 %" in said and "Algorithm 2 10 %" in said
    assert fig.axes[0].get_yscale() == "log" and fig.axes[1].get_yscale() == "log"
    assert all(line.get_linestyle() == "-" for line in fig.axes[0].lines[:2])  # no dashes
    plt.close("all")


def test_gamma_min_and_max_are_told_apart_and_function_error_is_a_running_rms():
    from lbcl_mj.report.figures import rolling_rms

    rng = np.random.default_rng(4)
    runs = {law: series(rng, law) for law in ("alg1", "baseline")}
    fig = compare_figures(runs, "t", 0.05, (0.1, 10.0))["excitation"]
    styles = {line.get_linestyle() for line in fig.axes[1].lines if len(line.get_xdata()) == K}
    assert styles == {"-", ":"}  # min solid, max dotted
    plt.close(fig)
    y = np.array([3.0, 4.0, np.nan, 0.0])
    assert np.allclose(rolling_rms(y, 2), [3.0, np.sqrt(12.5), 4.0, 0.0])
    fig = compare_figures(runs, "t", 0.05, (0.1, 10.0))["function_error"]
    top = fig.axes[0]
    assert "RMS over 2 s" in top.get_ylabel()
    assert top.get_legend().get_bbox_to_anchor().x0 > top.bbox.x1 - 1  # beside, not over
    plt.close("all")


def test_events_are_marked_on_every_time_axis():
    from lbcl_mj.report.figures import compare_figure_makers

    rng = np.random.default_rng(5)
    runs = {law: series(rng, law) for law in ("alg1", "baseline")}
    makers = compare_figure_makers(runs, "t", 0.05, (0.1, 10.0), None, [(1.2, "+2 kg payload")])
    for stem, make in makers.items():
        fig = make()
        for ax in [a for a in fig.axes if a.lines]:
            assert any(list(line.get_xdata()) == [1.2, 1.2] for line in ax.lines), stem
        assert "+2 kg payload" in [t.get_text() for t in fig.axes[0].texts], stem
        plt.close(fig)


def test_excitation_draws_lambda_e_and_gamma_bounds_and_says_why_no_baseline(figures):
    fig = figures["excitation"]
    words = " ".join(texts(fig))
    assert "lambda_e" in words and "0.05" in words and "Baseline: no stack term" in words
    assert r"\lambda_{\Gamma,\min}" in words and "max eig(Γ)" in words
    levels = {
        round(line.get_ydata()[0], 9)
        for ax in fig.axes
        for line in ax.get_lines()
        if len(set(line.get_ydata())) == 1
    }
    assert {0.05, 0.1, 10.0} <= levels


def test_coincident_threshold_is_a_fraction_of_the_panel_height():
    t, y = np.arange(10.0), np.zeros(10)
    near = [("alg1", t, y), ("alg2", t, y + 0.5 * COINCIDE), ("baseline", t, y)]
    far = [("alg1", t, y), ("alg2", t, y + 2 * COINCIDE), ("baseline", t, y)]
    assert "coincide" in coincident(near, 1.0) and coincident(far, 1.0) is None
    nan = [(w, t, np.full(10, np.nan)) for w in ("alg1", "alg2")]
    assert coincident(nan, 1.0) is None  # nothing defined to compare: not "coincide"


@pytest.mark.parametrize("x", [None, math.nan, float("nan")])
def test_undefined_cells_read_na(x):
    assert number(x) == "n/a" and percent(x) == "n/a"


def test_zero_has_no_sign():
    assert percent(-0.0001) == "0.0 %" and number(-1e-9, ".3f") == "0.000"
    assert percent(-0.012) == "-1.2 %" and number(0.5) == "0.5"


def test_band_errors_draw_each_band_over_its_own_distances_with_both_oracles():
    """Unequal bands at their positions, not joined; f̂ ≡ 0, θ* and θ*_traj drawn; the legend
    beside the axes, over no segment."""
    from lbcl_mj.report.figures import band_figure

    edges = [0.1, 0.3, 0.6]
    band = {f"f_band{i}": 0.1 * (i + 1) for i in range(4)}
    runs = {
        law: [{**band, **{f"f_band{i}_zero": 1.0 for i in range(4)}}]
        for law in ("alg1", "baseline")
    }
    oracle_band = {f"oracle_band{i}": 0.05 * (i + 1) for i in range(4)}
    oracle = {
        "per_law": {"alg1": {"band_edges": edges, **oracle_band}},
        "trajectory": {"per_law": {"alg1": {f"oracle_band{i}": 0.02 for i in range(4)}}},
    }
    fig = band_figure(runs, oracle, "test")
    ax = fig.axes[0]
    segs = ax.collections  # one LineCollection of 4 segments per law, f̂ ≡ 0, θ*, θ*_traj
    assert len(segs) == 2 + 3
    spans = [tuple(round(float(x), 6) for x in (s[0][0], s[1][0])) for s in segs[0].get_segments()]
    assert spans == [(0.0, 0.1), (0.1, 0.3), (0.3, 0.6), (0.6, 0.9)]
    assert all(len(line.get_xdata()) == 4 and line.get_linestyle() == "None" for line in ax.lines)
    legend = [t.get_text() for t in ax.get_legend().get_texts()]
    assert any("theta^*_{traj}" in t for t in legend) and any("theta^*$" in t for t in legend)
    assert ax.get_legend().get_bbox_to_anchor().x0 > ax.bbox.x1 - 1  # outside the axes
    plt.close(fig)


def test_the_data_figure_shows_the_visited_states_inside_omega_and_the_bands_by_error():
    """Four state pairs for n = 2, Ω's box in each, every test point coloured by its band's
    mean error; for n = 3 the two joints of largest spread."""
    from lbcl_mj.report.figures import data_figure, state_pairs

    rng = np.random.default_rng(1)
    t = np.linspace(0, 10, 500)
    visited = np.column_stack([0.5 * np.cos(t), 0.5 * np.sin(t), -0.5 * np.sin(t), 0.5 * np.cos(t)])
    X = rng.uniform(-1, 1, (400, 4))
    band = rng.integers(0, 4, 400)
    error = 0.1 * (band + 1) + 0.01 * rng.random(400)
    data = {"law": "alg1", "visited": visited, "X": X, "band": band, "error": error,
            "edges": (0.1, 0.3, 0.6), "lo": -np.ones(4), "hi": np.ones(4)}  # fmt: skip
    assert state_pairs(visited) == [(0, 1), (2, 3), (0, 2), (1, 3)]
    fig = data_figure(data, "test")
    panels = [ax for ax in fig.axes if ax.patches]
    assert len(panels) == 4
    cmap = plt.get_cmap("viridis")
    means = [error[band == k].mean() for k in range(4)]
    for ax in panels:
        assert len(ax.patches) == 1  # Ω's box
        bands, line = ax.lines[:4], ax.lines[4]
        assert [len(b.get_xdata()) for b in bands] == [int(np.sum(band == k)) for k in (3, 2, 1, 0)]
        for b, k in zip(bands, (3, 2, 1, 0), strict=True):  # far first; each its band's colour
            assert np.allclose(b.get_color(), cmap(means[k] / max(means)))
        assert line.get_color() == "k" and len(line.get_xdata()) == 500
    assert "0.1–0.3" in fig._supxlabel.get_text()
    plt.close(fig)
    three = np.column_stack([visited[:, :2], 0.01 * visited[:, 0], visited[:, 2:], visited[:, :1]])
    assert state_pairs(three) == [(0, 1), (3, 4), (0, 3), (1, 4)]  # joint 3 barely moves

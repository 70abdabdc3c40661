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


def test_coincident_curves_are_said_and_different_ones_are_not(figures):
    notes = [ax.get_title("left") for ax in figures["input"].axes]  # u, τ: the same for all laws
    assert len(notes) == 2 * N and all("the three laws coincide" in s for s in notes)
    assert not any("coincide" in ax.get_title("left") for ax in figures["tracking_error"].axes)


def test_excitation_draws_lambda_e_and_gamma_bounds_and_says_why_no_baseline(figures):
    fig = figures["excitation"]
    words = " ".join(texts(fig))
    assert "lambda_e" in words and "0.05" in words and "Baseline: no stack term" in words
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

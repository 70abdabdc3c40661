"""The laws are a family: a fourth law, registered here in the test suite alone, runs through
`compare` — columns, figures, recording and report — without a line of the package changed."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import REPO
from test_recording import rows_by_entity, short

from lbcl_mj.errors import ConfigError, ScenarioError
from lbcl_mj.laws import LAWS, OUTPUT, Law, get_law, law_names, register, unregister
from lbcl_mj.report.compare import write_comparison
from lbcl_mj.report.figures import compare_figures
from lbcl_mj.scenario import load_scenario
from lbcl_mj.studies.compare import compare

GRADIENT = Law(
    name="gradient",
    label="Gradient, fixed Γ",
    equation="θ̂̇ = proj(Γ(0) Φ′ᵀ r + dither): no stack, no LS gain",
    residual=OUTPUT,
    overrides=(("gamma1", 0.0), ("gamma2", 0.0), ("beta", 0.0)),
    color="#2ca02c",
    dash="-.",
)


@pytest.fixture
def fourth_law():
    register(GRADIENT)
    yield GRADIENT
    unregister(GRADIENT.name)


def test_the_paper_laws_are_records_with_what_the_rest_needs():
    assert law_names()[:3] == ("alg1", "alg2", "baseline")
    assert [LAWS[n].has_stack for n in ("alg1", "alg2", "baseline")] == [True, True, False]
    assert LAWS["baseline"].gains(
        {"beta": 0.01, "gamma1": 0.12, "gamma2": 0.005, "gamma3": 0.001}
    ) == {"beta": 0.01, "gamma1": 0.0, "gamma2": 0.0, "gamma3": 0.001}
    assert LAWS["alg1"].rgb == (31, 119, 180)
    with pytest.raises(ConfigError, match="already registered"):
        register(LAWS["alg1"])
    with pytest.raises(ConfigError, match="overrides"):
        Law(name="x", label="x", equation="", residual=OUTPUT, overrides=(("k1", 1.0),))


def test_a_registered_law_is_a_valid_scenario_choice_and_an_unregistered_one_is_not(fourth_law):
    path = REPO / "scenarios" / "arm" / "circular.toml"
    assert load_scenario(path, {"law": "gradient"}).law == "gradient"
    unregister("gradient")
    with pytest.raises(ScenarioError, match=r"'law'.*expected one of"):
        load_scenario(path, {"law": "gradient"})
    with pytest.raises(ConfigError, match="unknown law 'gradient'"):
        get_law("gradient")
    register(GRADIENT)


def test_a_fourth_law_runs_through_compare_with_figures_recording_and_report(tmp_path, fourth_law):
    cmp = compare(short(tmp_path, 3.0), [0], workers=1)
    assert cmp.laws == ("alg1", "alg2", "baseline", "rbf_cl", "regressor_cl", "gradient")
    out = tmp_path / "cmp"
    figures = write_comparison(cmp, out)
    md = (out / "report.md").read_text()
    header = next(line for line in md.splitlines() if line.startswith("| |"))
    assert header.count("|") == 8 and "Gradient, fixed Γ" in header  # label + 6 law columns
    assert md.splitlines()[0].endswith("Composite, true regressor and Gradient, fixed Γ")
    assert cmp.tuning is not None and "gradient" in cmp.tuning["scale"]  # tuned on first use
    rank = next(line for line in md.splitlines() if line.startswith("| max rank"))
    assert rank.split(" | ")[-1].strip(" |") == "n/a"  # no stack term: not applicable
    fe = next(line for line in md.splitlines() if line.startswith("Finite excitation"))
    assert "alg1" in fe and "gradient" not in fe
    # its own gains: Γ never adapts (β = 0, γ1 = 0), so Γ's spectrum stays Γ(0) = I
    s = cmp.series["gradient"]
    assert np.all(s["gamma_eig_min"] == 1.0) and np.all(s["gamma_eig_max"] == 1.0)
    assert not np.array_equal(s["theta"][-1], s["theta"][0])  # but it learns
    assert cmp.runs["gradient"][0]["stack_rank_max"] is None
    legend = [
        t.get_text()
        for t in compare_figures(cmp.series, "t", 0.05, (0.1, 10.0))["function_error"]
        .axes[0]
        .get_legend()
        .get_texts()
    ]
    assert "Gradient, fixed Γ" in legend and len(figures) == 8
    rows, _ = rows_by_entity(out / "recording.rrd")
    assert rows["/gradient/function/f/joint1"] == 300

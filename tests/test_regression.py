"""The regression setting of Sec. II: NLR laws 1, 2 and the gradient estimator learn f."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from conftest import REPO

from lbcl_mj.cli import main
from lbcl_mj.errors import ConfigError
from lbcl_mj.identify.oracle import oracle_for
from lbcl_mj.identify.regression import disturbance, gradient_rate, nlr_rate, regress
from lbcl_mj.scenario import load_scenario
from lbcl_mj.sim import build, initial_theta

SCENARIO = REPO / "scenarios" / "regression" / "f1_multisine.toml"


def _scenario(duration: float, **regression):
    sc = load_scenario(SCENARIO)
    return dataclasses.replace(
        sc,
        sim=dataclasses.replace(sc.sim, duration=duration),
        regression=dataclasses.replace(sc.regression, **regression),
        oracle=dataclasses.replace(sc.oracle, omega_points=300, trajectory_points=300, restarts=1),
    )


def test_update_brackets_are_the_printed_sums_with_corrected_signs():
    rng = np.random.default_rng(0)
    N, n, rho = 7, 2, 5
    y, phi, jac, theta = (rng.normal(size=s) for s in ((N, n), (N, n), (N, n, rho), (rho,)))
    one = sum(jac[i].T @ (y[i] - phi[i]) for i in range(N))
    two = sum(jac[i].T @ (y[i] - jac[i] @ theta) for i in range(N))
    np.testing.assert_allclose(
        nlr_rate("nlr1", y, phi, jac, theta, 0.3, 0.1), 0.3 * one - 0.1 * theta, atol=1e-12
    )
    np.testing.assert_allclose(
        nlr_rate("nlr2", y, phi, jac, theta, 0.3, 0.1), 0.3 * two - 0.1 * theta, atol=1e-12
    )
    g = gradient_rate(y[0], phi[0], jac[0], theta, 2.0, 0.01)
    np.testing.assert_allclose(g, 2.0 * (jac[0].T @ (y[0] - phi[0]) - 0.01 * theta), atol=1e-12)
    assert all(np.linalg.norm(disturbance(t, 0.05)) <= 0.05 + 1e-15 for t in np.linspace(0, 9, 50))


def test_every_law_learns_f_and_the_printed_nlr2_sign_does_not():
    """15 s of y = f1 + δ along the multisine: the off-trajectory error halves for each
    corrected law; with the printed sign (E3) NLR 2 runs to the projection boundary."""
    sc = _scenario(15.0)
    setup = build(sc)
    theta_star, theta0 = oracle_for(setup).theta, initial_theta(sc, setup.net, 0)
    for law in ("nlr1", "nlr2", "gradient"):
        s = regress(setup, law, theta0, theta_star)
        assert s["f_off_err"][-1] < 0.6 * s["f_off_err"][0], law
        assert np.mean(s["f_err"][-500:]) < 0.6 * np.mean(s["f_err"][:100]), law
        assert s["f_dist"][-1] < s["f_dist"][0], law  # nearer Φ(·, θ*) in function space
    printed = dataclasses.replace(setup, scenario=_scenario(15.0, nlr2_sign="printed"))
    s = regress(printed, "nlr2", theta0, theta_star)
    assert s["f_off_err"][-1] > 10 * s["f_off_err"][0]


def test_regress_command_writes_its_report(tmp_path):
    path = tmp_path / "reg.toml"
    text = SCENARIO.read_text().replace("duration = 100.0", "duration = 2.0")
    text += "\n[oracle]\nomega_points = 100\ntrajectory_points = 100\nrestarts = 1\n"
    path.write_text(text.replace("../../models/", (REPO / "models").as_posix() + "/"))
    assert main(["regress", str(path), "--out", str(tmp_path / "o")]) == 0
    md = (tmp_path / "o" / "report.md").read_text()
    assert all(f"| {law} |" in md for law in ("NLR law 1", "NLR law 2", "gradient estimator"))
    assert "‖Φ(θ̂(T)) − Φ(θ*)‖" in md and "‖θ̂(T) − θ*‖" not in md
    assert (tmp_path / "o" / "regression_errors.png").stat().st_size > 0
    with pytest.raises(ConfigError, match="unknown regression law"):
        regress(build(load_scenario(path)), "nlr3", np.zeros(28), np.zeros(28))


def test_the_regression_figure_names_its_laws_and_units():
    from lbcl_mj.report.regression import _figure

    t = np.arange(5) * 0.1
    s = {k: np.linspace(1, 2, 5) for k in ("f_dist", "f_err", "f_off_err")} | {"t": t}
    fig = _figure({"nlr1": s, "gradient": s})
    assert all("[rad/s²]" in ax.get_ylabel() and ax.get_yscale() == "log" for ax in fig.axes)
    names = [x.get_text() for x in fig.axes[0].get_legend().get_texts()]
    assert names == ["NLR law 1", "gradient estimator"]

"""The second reading of Sec. VI (scenarios/paper_as_run/) and the options it needs: θ̂(0)
distributions, the dither's shape and placement, the plant stepped at the control step, and
the ablation that walks from one reading to the other."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import REPO

from lbcl_mj.cli import main
from lbcl_mj.errors import ScenarioError
from lbcl_mj.laws.dither import DITHER_GAMMA, DITHER_NONE, GROUP, PRINTED, dither
from lbcl_mj.laws.update import theta_step
from lbcl_mj.network import DNN
from lbcl_mj.network.init import draw_theta, xavier_std
from lbcl_mj.scenario import load_scenario
from lbcl_mj.sim import build
from lbcl_mj.studies.ablation import STEPS, cumulative, plan

PAPER, AS_RUN = REPO / "scenarios" / "paper", REPO / "scenarios" / "paper_as_run"
EXPERIMENTS = ("f1_circular", "f1_sinusoid", "f2_circular", "f2_sinusoid")


def comparable(sc) -> dict:
    values = sc.to_dict()
    for key in ("name", "description", "source", "notes", "changes", "tuned"):  # its own tuning
        values.pop(key)
    return values


@pytest.mark.parametrize("name", EXPERIMENTS)
def test_paper_as_run_is_the_paper_plus_the_three_evidence_based_changes(name):
    as_run = load_scenario(AS_RUN / f"{name}.toml")
    assert comparable(as_run) == comparable(
        load_scenario(PAPER / f"{name}.toml", dict(cumulative(3)))
    )
    assert as_run.network.widths == [2, 2, 2, 2] and build(as_run).net.rho == 34
    assert as_run.gains.gamma3 == 0.001 and as_run.initial.theta_init == "uniform"  # as printed
    assert "AS RUN" in (AS_RUN / f"{name}.toml").read_text()  # each deviation says why


def test_xavier_draw_has_the_layer_variance_2_over_fan_in_plus_1_plus_fan_out():
    net = DNN(4, [2, 2, 2, 2], 2, backend="numpy")
    rng = np.random.default_rng(0)
    draws = np.array([draw_theta(net, rng, "xavier") for _ in range(4000)])
    for (rows, cols), sl in zip(net.shapes, net.layer_slices(), strict=True):
        var = xavier_std(rows, cols) ** 2
        assert var == pytest.approx(2 / (rows + cols))
        layer = draws[:, sl]
        assert np.var(layer) == pytest.approx(var, rel=0.05)  # 4000·r·c samples: ±≈2 %
        assert abs(np.mean(layer)) < 0.02


def test_uniform_draw_is_the_draw_every_earlier_result_used_and_patil_is_half_of_it():
    net = DNN(4, [2, 2, 2], 2, backend="numpy")
    same = np.random.default_rng(7).uniform(-1, 1, net.rho)
    np.testing.assert_array_equal(draw_theta(net, np.random.default_rng(7)), same)
    np.testing.assert_array_equal(draw_theta(net, np.random.default_rng(7), "patil"), 0.5 * same)


def test_the_groups_dither_is_positive_and_the_printed_one_is_as_printed():
    t = np.linspace(0, 200, 20001)
    group = np.array([dither(x, GROUP) for x in t])
    printed = np.array([dither(x, PRINTED) for x in t])
    assert group.min() > 0 and 2.5 < group.mean() < 3.5  # constant sign, mean ≈ 3
    assert (
        printed.min() < 1.0 < group.min() + 1.0 and dither(0.0) == 1.0 and dither(0.0, GROUP) == 2.0
    )
    x = 0.7
    expected = (
        np.cos(0.2 * x) ** 2
        + np.sin(2 * x) ** 2 * np.cos(0.1 * x)
        + np.sin(-1.2 * x) ** 2 * np.cos(0.5 * x)
        + np.sin(x) ** 2
    )
    assert dither(x) == pytest.approx(expected, rel=1e-14)


def test_dither_inside_gamma_is_gamma_applied_to_the_dither_term():
    rng = np.random.default_rng(3)
    rho, dt, d = 6, 0.01, 0.37  # d = γ3·d(t)
    A = rng.normal(size=(rho, rho))
    Gamma = A @ A.T + np.eye(rho)  # positive definite, not diagonal: Γ mixes the dither
    theta, tau = 0.1 * rng.normal(size=rho), rng.normal(size=rho)  # deep inside Θ: no projection
    chol = np.linalg.cholesky(np.linalg.inv(Gamma))  # the laws take Γ as Γ⁻¹'s factor
    inside = theta_step(theta, tau, chol, d, DITHER_GAMMA, 100.0, 1000.0, dt)
    without = theta_step(theta, tau, chol, d, DITHER_NONE, 100.0, 1000.0, dt)
    np.testing.assert_allclose(inside - without, dt * Gamma @ np.full(rho, d), rtol=1e-12)
    np.testing.assert_allclose(inside, theta + dt * Gamma @ (tau + d), rtol=1e-12)


def test_plant_stepped_at_the_control_step_is_a_hand_written_semi_implicit_euler_step():
    setup = build(load_scenario(AS_RUN / "f1_circular.toml"))
    plant, h = setup.plant, 0.01  # [s]
    assert setup.substeps == 1 and plant.model.opt.timestep == h
    q, v = np.array([1.0472, -0.5236]), np.zeros(2)
    plant.reset(q, v)
    qacc, rng = np.empty(2), np.random.default_rng(4)
    for _ in range(50):
        u = rng.uniform(-20, 20, 2)
        plant.apply(u)
        plant.advance(1, qacc)
        v = v + h * (setup.truth(np.r_[q, v][None])[0] + u)  # velocity first …
        q = q + h * v  # … then the position with the new velocity
        np.testing.assert_allclose(plant.state()[0], q, rtol=0, atol=1e-12)
        np.testing.assert_allclose(plant.state()[1], v, rtol=0, atol=1e-12)
    plant.close()


def test_changes_are_validated_like_the_file_naming_the_key():
    with pytest.raises(ScenarioError, match=r"initial\.theta_init"):
        load_scenario(PAPER / "f1_circular.toml", {"initial.theta_init": "gaussian"})
    with pytest.raises(ScenarioError, match=r"dither\.shape"):
        load_scenario(PAPER / "f1_circular.toml", {"dither.shape": 3})


def test_ablation_rows_are_cumulative_and_cover_every_experiment_law_and_seed():
    assert cumulative(0) == () and len(cumulative(len(STEPS) - 1)) == len(STEPS) - 1
    jobs, keys = plan([0, 1], scan=True)
    assert len(jobs) == (len(STEPS) + 7) * 4 * 3 * 2 and len(set(keys)) == len(keys) // 2
    last = load_scenario(jobs[-1].scenario, dict(jobs[-1].changes))
    assert last.gains.gamma3 == 0.05 and last.dither.placement == "gamma"


def test_reproduce_refuses_a_folder_without_the_four_experiments(tmp_path, capsys):
    assert main(["reproduce", "--scenarios", str(tmp_path), "--out", str(tmp_path / "o")]) == 2
    assert "--scenarios" in capsys.readouterr().err and not (tmp_path / "o").exists()


def test_the_groups_stack_bug_is_a_labelled_diagnostic_taking_every_point_at_the_state():
    """stack.evaluate_at = "current_state": Φ̃, Φ̃′ of every stack point are the current
    state's (the bug of the group's later code); the scenario's notes say it is a diagnostic."""
    from lbcl_mj.laws.excitation import stacked
    from lbcl_mj.sim.loop import _work, step_params
    from lbcl_mj.sim.step import stack_points
    from lbcl_mj.stack.history import N_SNAP, new_stack

    sc = load_scenario(PAPER / "f1_circular.toml", {"stack.evaluate_at": "current_state"})
    assert any(n.startswith("DIAGNOSTIC") for n in sc.notes)
    assert not any("DIAGNOSTIC" in n for n in load_scenario(PAPER / "f1_circular.toml").notes)
    setup = build(sc)
    net, rng = setup.net, np.random.default_rng(5)
    stack = new_stack(10, 5, 4 + 2 + 2 + 2)
    stack.snap[:6] = rng.normal(size=(6, 10))
    stack.counters[N_SNAP] = 6
    theta, X = rng.uniform(-1, 1, net.rho), rng.normal(size=(1, 4))
    args = net.kernel_args(raw=True)
    phi_x, jac_x = net.forward(X, theta), net.jacobian(X, theta)
    work = _work(setup, args)
    p = step_params(setup)
    _, _, phi_i, Jt = stack_points(p, args, theta, stack, 2, phi_x, jac_x[0].T.copy(), work)
    np.testing.assert_array_equal(phi_i, np.repeat(phi_x, 6, axis=0))
    np.testing.assert_array_equal(Jt, stacked(np.repeat(jac_x, 6, axis=0)))
    setup.plant.close()

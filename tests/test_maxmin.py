"""The maxmin history-stack policy: it never lowers the stack's λmin at an admission, it keeps
the best-excited subset where the answer is known, and the window policy is unchanged."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from conftest import arm_scenario, paper_scenario

from lbcl_mj.laws.excitation import stack_information
from lbcl_mj.network import DNN
from lbcl_mj.runs import run
from lbcl_mj.stack.history import N_SNAP, new_stack, stack_append, stack_record, window_snapshot
from lbcl_mj.stack.maxmin import leximin_better, leximin_spectrum, maxmin_refresh, offer

RTOL = 1e-10


def test_leximin_prefers_rank_then_lambda_min():
    zero_rank2 = np.array([0.0, 1.0, 5.0])
    assert leximin_better(np.array([1e-3, 1.0, 5.0]), zero_rank2)  # full rank beats rank 2
    assert leximin_better(np.array([0.0, 2.0, 3.0]), zero_rank2)  # same rank, larger λ
    assert not leximin_better(zero_rank2, zero_rank2)  # strict
    S = np.diag([1e-20, 1.0, 2.0])  # 1e-20 ≤ rtol·λmax: numerically zero
    np.testing.assert_array_equal(leximin_spectrum(S, RTOL), [0.0, 1.0, 2.0])


def test_offer_never_lowers_lambda_min_and_swaps_only_to_improve():
    rng = np.random.default_rng(0)
    N, n, rho = 6, 1, 4
    J = rng.normal(size=(N, n, rho)) * rng.uniform(0.1, 2, (N, 1, 1))
    S = stack_information(J)
    swaps = 0
    for _ in range(300):
        before = leximin_spectrum(S, RTOL)
        Jc = rng.normal(size=(n, rho)) * rng.uniform(0.01, 3)
        out, which = offer(S, J, Jc.reshape(1, n, rho), RTOL)
        assert which == 0
        after = leximin_spectrum(S, RTOL)
        np.testing.assert_allclose(S, stack_information(J), rtol=1e-9, atol=1e-12)  # S tracks J
        if out < 0:
            np.testing.assert_array_equal(after, before)
        else:
            swaps += 1
            assert after[0] >= before[0] and leximin_better(after, before)
    assert 5 < swaps < 300  # it does swap, and it does refuse


def test_keeps_the_best_excited_subset_of_a_constructed_stream():
    """ρ = 3, room for 3 samples: a stream of repeated e1's, then e2 and e3 (weaker), then more
    e1's. The subset of largest λmin is {e1, 0.5 e2, 0.8 e3} (λmin = 0.25); a window of 3
    ends holding e1's only (λmin = 0)."""
    e = np.eye(3)
    stream = [e[0]] * 4 + [0.5 * e[1], 0.8 * e[2]] + [e[0], 2 * e[0], 0.1 * e[1]] * 3
    J = np.array([v.reshape(1, 3) for v in stream[:3]])
    S = stack_information(J)
    for v in stream[3:]:
        offer(S, J, v.reshape(1, 1, 3), RTOL)

    def lam_min(subset) -> float:
        return np.linalg.eigvalsh(sum(np.outer(stream[i], stream[i]) for i in subset))[0]

    lam_best = max(lam_min(c) for c in itertools.combinations(range(len(stream)), 3))
    assert lam_best == pytest.approx(0.25)
    assert np.linalg.eigvalsh(S)[0] == pytest.approx(lam_best, rel=1e-12)


def test_refresh_on_a_network_fills_then_keeps_a_full_set_with_rising_excitation():
    net = DNN(4, [2, 2, 2], 2, backend="numba")
    args = net.kernel_args(raw=True)
    theta = np.random.default_rng(1).uniform(-1, 1, net.rho)
    rng = np.random.default_rng(2)
    W, width = 20, 4 + 2 + 2 + 2
    stack = new_stack(W, 5, width)
    lam = []
    for k in range(400):
        row = np.zeros(width)
        row[:4] = 0.7 * np.array([np.cos(k / 9), np.sin(k / 9), -np.sin(k / 9), np.cos(k / 9)])
        row[:4] += 0.05 * rng.normal(size=4)
        if stack_append(stack, row, 5):
            maxmin_refresh(stack, 5, theta, args, net.act_id, 2, RTOL)
            X = stack.snap[: stack.counters[N_SNAP], :4]
            lam.append(leximin_spectrum(stack_information(net.jacobian(X, theta)), RTOL))
    assert stack.counters[N_SNAP] == W
    full = lam[W // 5 - 1 :]  # from the first full set on
    assert all(not leximin_better(a, b) for a, b in itertools.pairwise(full))  # never worse
    assert leximin_better(full[-1], full[0])  # and better at the end


def test_window_policy_is_the_ring_copy_oldest_first():
    a, b = new_stack(4, 2, 1), new_stack(4, 2, 1)
    for k in range(11):
        row = np.array([float(k)])
        due = stack_append(b, row, 2)
        if due:
            window_snapshot(b)
        assert stack_record(a, row, 2) == due
    np.testing.assert_array_equal(a.snap[: a.counters[N_SNAP], 0], [6.0, 7.0, 8.0, 9.0])
    np.testing.assert_array_equal(a.snap, b.snap)


def test_maxmin_on_the_arm_circle_raises_the_stacks_excitation():
    """A short run (20 s): the maxmin stack's largest λmin is far above the window's."""
    runs = {
        p: run(arm_scenario("circular", 20.0, stack={"policy": p}), "alg1", 0)[0]
        for p in ("window", "maxmin")
    }
    lam = {p: r.metrics["stack_lambda_min_max"] for p, r in runs.items()}
    rank = {p: r.metrics["stack_rank_max"] for p, r in runs.items()}
    assert lam["maxmin"] >= 10 * lam["window"] and rank["maxmin"] >= rank["window"]
    assert not runs["maxmin"].diverged


def test_baseline_runs_with_either_policy_unchanged():
    """The baseline reads no stack: the policy cannot change its numbers."""
    sc = paper_scenario(duration=6.0)
    a = run(sc, "baseline", 0)[0]
    b = run(paper_scenario(duration=6.0, stack={"policy": "maxmin"}), "baseline", 0)[0]
    np.testing.assert_array_equal(a.theta_final, b.theta_final)


def test_stack_study_plans_both_policies_and_reports_na_for_the_baseline():
    from lbcl_mj.report.stack_study import _line
    from lbcl_mj.studies.stack_study import plan, study_scenarios

    scenarios = study_scenarios()
    assert {p.parent.name for p in scenarios} == {"paper", "arm"} and len(scenarios) == 8
    jobs = plan(scenarios[:1], [0, 1])
    assert len(jobs) == 2 * 2 * 3 and {dict(j.changes)["stack.policy"] for j in jobs} == {
        "window",
        "maxmin",
    }
    m = {
        "stack_lambda_min_max": None,
        "stack_rank_max": None,
        "fe_time": None,
        "rms_f": 0.5,
        "rms_f_offtraj": 0.6,
        "rho": 28,
        "function_distance_omega": 0.7,
        "function_distance_trajectory": 0.8,
    }
    window = [{**m, "rms_f": 1.0, "rms_f_offtraj": 0.6}]
    floors = {"omega": (0.1, 0.2), "trajectory": (0.05, 0.3)}
    cells = _line("maxmin", "baseline", [m], floors, window)
    assert cells.count("n/a") == 3 and "| 0.7 | 0.8 | 0.5 | 0.6 | 0.1 / 0.2 | 0.05 / 0.3 |" in cells
    assert "50.0 %" in cells and "0.0 %" in cells  # 1 − 0.5/1.0 on, 1 − 0.6/0.6 off

"""FE monitor: the rank test of Lemma 1 (iii) and the first time λmin(ΣΦ′ᵀΦ′) ≥ λ_e."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import paper_scenario

from lbcl_mj.identify import fe_metrics
from lbcl_mj.laws import fe_monitor, numerical_rank, stack_information
from lbcl_mj.runs import run


@pytest.mark.parametrize("rank", [0, 1, 5, 17, 28])
def test_rank_test_finds_the_rank_of_a_constructed_stack(rank):
    rng = np.random.default_rng(rank)
    N, n, rho = 40, 2, 28
    flat = rng.normal(size=(N * n, rank)) @ rng.normal(size=(rank, rho))  # rank ≤ `rank`
    S = stack_information(flat.reshape(N, n, rho))
    lam, r = fe_monitor(S, 1e-10)
    assert r == rank
    assert np.isclose(lam, np.linalg.eigvalsh(S)[0], atol=1e-9 * max(1.0, np.abs(S).max()))
    assert (lam > 1e-6) == (rank == rho)


def test_rank_of_a_thin_stack_is_at_most_its_rows():
    J = np.random.default_rng(1).normal(size=(5, 2, 28))  # 10 rows < ρ = 28
    assert fe_monitor(stack_information(J), 1e-10)[1] == 10
    assert numerical_rank(np.zeros(4), 1e-10) == 0


def test_fe_time_is_the_first_sample_at_or_above_lambda_e():
    t = np.arange(10.0)
    lam = np.array([np.nan, np.nan, 1e-6, 1e-4, 2e-3, 5e-3, 1e-4, 3e-3, 4e-3, 6e-3])
    rank = np.array([np.nan, np.nan, 3, 10, 28, 28, 27, 28, 28, 28])
    m = fe_metrics(t, lam, rank, 1e-3, 28)
    assert m["fe_time"] == 4.0 and m["full_rank_time"] == 4.0
    assert m["fe_hold_fraction"] == pytest.approx(5 / 6)
    assert m["stack_rank_max"] == 28 and m["stack_lambda_min_max"] == 6e-3
    never = fe_metrics(t, lam, rank, 1.0, 28)
    assert never["fe_time"] is None and never["fe_hold_fraction"] is None


def test_run_reports_the_fe_monitor():
    """The paper's circular reference never excites every direction: FE fails, rank < ρ."""
    sc = paper_scenario("f1_circular", duration=8.0)
    result, _ = run(sc, "alg1", 0)
    m, s = result.metrics, result.series
    assert m["rho"] == 28 and 0 < m["stack_rank_max"] < 28
    assert m["fe_time"] is None and m["stack_lambda_min_max"] < sc.metrics.lambda_e
    monitored = np.isfinite(s["stack_rank"])
    assert monitored.any() and np.all(s["t"][monitored] >= sc.stack.t_delta)
    base, _ = run(sc, "baseline", 0)
    assert base.metrics["stack_rank_max"] is None  # no stack term: not applicable
    assert base.metrics["stack_lambda_min_max"] is None and base.metrics["fe_time"] is None

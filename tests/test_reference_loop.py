"""The compiled run against the independent reference loop (tests/reference_loop.py: the
paper's equations in plain NumPy), on the paper plant and on the arm, past t_Δ so the history
stack, the LS gain and the observer all act."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import arm_scenario, paper_scenario
from reference_loop import reference_loop

from lbcl_mj.runs import run

CASES = {
    "paper_alg1": (lambda: paper_scenario("f1_circular", 6.0), "alg1"),
    "paper_alg2": (lambda: paper_scenario("f2_sinusoid", 6.0), "alg2"),
    "arm_alg1": (lambda: arm_scenario("circular", 6.0), "alg1"),
    "paper_rbf_cl": (lambda: paper_scenario("f1_circular", 6.0), "rbf_cl"),
    "arm_rbf_cl": (lambda: arm_scenario("circular", 6.0), "rbf_cl"),
    "paper_alg1_exact_acceleration": (
        lambda: paper_scenario("f1_circular", 6.0, stack={"acceleration": "exact"}),
        "alg1",
    ),
}
TOL = 1e-9  # accumulated round-off of 600 steps (a different Γ inverse, tanh from one exp)


@pytest.mark.parametrize("case", sorted(CASES))
def test_the_compiled_run_follows_the_papers_equations(case):
    make, law = CASES[case]
    sc = make()
    result, theta0 = run(sc, law, 0)
    ref = reference_loop(sc, law, theta0)
    s = result.series
    assert len(ref["theta"]) == len(s["theta"]) == 600
    assert s["stack_n"][-1] == sc.stack.window  # the stack was full at the end
    for key in ("q", "u", "delta_hat", "theta"):
        scale = max(1.0, float(np.abs(ref[key]).max()))
        np.testing.assert_allclose(s[key], ref[key], rtol=0, atol=TOL * scale, err_msg=key)
    assert np.abs(s["theta"][-1] - s["theta"][300]).max() > 1e-3  # and θ̂ moved after t_Δ

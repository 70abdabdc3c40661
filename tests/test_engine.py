"""The compiled loop (sim/engine.py) equals the Python loop and the interpreted reference."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import numpy as np
import pytest
from conftest import paper_scenario

from lbcl_mj.runs import run
from lbcl_mj.sim import engine

pytestmark = pytest.mark.skipif(not engine.ENABLED, reason="needs numba")
SKIP = {"step_wall"}


def _pair(law: str, name: str = "f1_circular", duration: float = 5.0, **sections):
    out = {}
    for eng in ("compiled", "python"):
        sim = {"engine": eng, "duration": duration}
        out[eng], _ = run(paper_scenario(name, sim=sim, **sections), law, 3)
    return out["compiled"], out["python"]


def _assert_same(a, b, atol: float) -> None:
    assert a.metrics["steps"] == b.metrics["steps"]
    for key in a.series.keys() - SKIP:
        np.testing.assert_allclose(a.series[key], b.series[key], rtol=0, atol=atol, err_msg=key)
    np.testing.assert_allclose(a.theta_final, b.theta_final, rtol=0, atol=atol)
    assert a.metrics["saturated_steps"] == b.metrics["saturated_steps"]


@pytest.mark.parametrize("law", ["alg1", "alg2", "baseline"])
@pytest.mark.parametrize("name", ["f1_circular", "f2_sinusoid"])
def test_compiled_loop_equals_python_loop(law, name):
    fast, ref = _pair(law, name)
    _assert_same(fast, ref, 1e-12)
    assert np.isfinite(fast.series["stack_lambda_min"]).any() == (law != "baseline")


@pytest.mark.parametrize(
    "sections",
    [
        {"stack": {"reevaluate": False}},
        {"dither": {"placement": "gamma"}},
        {"observer": {"input_sign": "printed", "r_hat0": "zero"}},
        {"gain": {"lambda_min": 0.05}},  # Γ reaches its lower bound: steps are held
    ],
    ids=lambda s: next(iter(s)),
)
def test_compiled_loop_equals_python_loop_for_every_option(sections):
    fast, ref = _pair("alg1", duration=4.0, **sections)
    _assert_same(fast, ref, 1e-12)


def test_compiled_loop_matches_the_interpreted_reference():
    """LBCL_MJ_NO_JIT=1 and the numpy network: every equation run by the interpreter."""
    code = (
        "import json, sys; sys.path.insert(0, 'tests'); from conftest import paper_scenario;"
        "from lbcl_mj.runs import run;"
        "r, _ = run(paper_scenario('f1_circular', duration=3.0, network={'backend': 'numpy'}),"
        " 'alg1', 3); print(json.dumps({k: r.series[k].tolist() for k in ('q', 'f_hat', "
        "'theta_norm', 'f_off_err')}))"
    )
    env = dict(os.environ, LBCL_MJ_NO_JIT="1")
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    done = subprocess.run([sys.executable, "-c", code], env=env, cwd=root, check=True,
                          capture_output=True, text=True)  # fmt: skip
    ref = json.loads(done.stdout)
    fast, _ = run(paper_scenario("f1_circular", duration=3.0), "alg1", 3)
    for key, values in ref.items():
        np.testing.assert_allclose(fast.series[key], np.array(values), rtol=0, atol=1e-12)


def test_interrupt_between_chunks_keeps_the_steps_done(monkeypatch):
    real, calls = engine._run, {"n": 0}

    def run_chunk(*args):
        calls["n"] += 1
        if calls["n"] == 2:
            raise KeyboardInterrupt
        return real(*args)

    monkeypatch.setattr(engine, "_run", run_chunk)
    result, _ = run(paper_scenario("f1_circular", duration=30.0), "alg1", 0)
    assert result.interrupted and result.metrics["steps"] == engine.CHUNK
    assert np.isfinite(result.metrics["rms_e"]) and not result.diverged

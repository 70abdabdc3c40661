"""Sensing as on a real arm (sim/measure.py): every option against what it must do."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from conftest import ARM, arm_scenario

from lbcl_mj.errors import ScenarioError
from lbcl_mj.runs import run
from lbcl_mj.scenario import load_scenario
from lbcl_mj.scenario.schema import SensingConfig
from lbcl_mj.sim.measure import measure, sensing_for

DT = 0.01


def scenario_with(**sensing):
    sc = arm_scenario("circular", 4.0)
    return dataclasses.replace(sc, sensing=SensingConfig(**sensing))


def measured(sc, X: np.ndarray, seed: int = 0) -> np.ndarray:
    """measure() over a sequence of true states X (K, 2n)."""
    s = sensing_for(sc, ("hinge", "hinge"), len(X), seed)
    return np.array([measure(k, x.copy(), s) for k, x in enumerate(X)])


def sine(K: int = 600, w: float = 3.0) -> tuple[np.ndarray, np.ndarray]:
    t = DT * np.arange(K)
    X = np.stack(
        [
            0.4 * np.sin(w * t),
            0.2 * np.sin(w * t),
            0.4 * w * np.cos(w * t),
            0.2 * w * np.cos(w * t),
        ],
        axis=1,
    )
    return t, X


def test_the_default_is_exact_and_the_same_array():
    sc = arm_scenario("circular", 1.0)
    X = np.array([0.1, 0.2, 0.3, 0.4])
    s = sensing_for(sc, ("hinge", "hinge"), 10, 0)
    assert not s.active and measure(0, X, s) is X


def test_quantization_rounds_to_the_encoders_grid():
    _, X = sine()
    out = measured(scenario_with(counts=4096), X)
    step = 2 * math.pi / 4096
    np.testing.assert_allclose(out[:, :2] / step, np.round(out[:, :2] / step), atol=1e-9)
    assert np.abs(out[:, :2] - X[:, :2]).max() <= step / 2 + 1e-15
    np.testing.assert_array_equal(out[:, 2:], X[:, 2:])  # the velocity as MuJoCo has it


def test_filtered_difference_velocity_of_a_sine_matches_the_analytic_filtered_derivative():
    w, fc = 3.0, 8.0
    t, X = sine(w=w)
    out = measured(scenario_with(velocity="difference", filter_order=1, cutoff_hz=fc), X)
    # backward difference of sin: ω·sinc-gain, half a step late; a first-order low-pass with
    # a = 1 − e^{−2π f_c dt}: gain 1/|1 + (e^{iωdt} − 1)/a| and its phase
    z = np.exp(1j * w * DT)
    diff = (1 - 1 / z) / DT  # the backward difference's response to e^{iωt}
    a = 1 - math.exp(-2 * math.pi * fc * DT)
    filt = a / (1 - (1 - a) / z)  # y_k = y_{k-1} + a (v_k − y_{k-1})
    h = diff * filt
    expected = 0.4 * np.imag(h * np.exp(1j * w * t))  # response to 0.4 sin(ωt) = Im(0.4 e^{iωt})
    late = t > 1.0  # after the start-up transient
    np.testing.assert_allclose(out[late, 2], expected[late], atol=1e-9)


def test_a_k_step_delay_shifts_the_measured_series_by_exactly_k_steps():
    _, X = sine()
    plain = measured(scenario_with(position_noise=1e-3), X)
    late = measured(scenario_with(position_noise=1e-3, delay=3), X)
    np.testing.assert_array_equal(late[3:], plain[:-3])
    np.testing.assert_array_equal(late[:3], np.repeat(plain[:1], 3, axis=0))


def test_the_noise_stream_is_the_runs_own_and_never_changes_theta0():
    a = run(scenario_with(position_noise=1e-4), "alg1", 3)[0].series
    b = run(scenario_with(position_noise=1e-3), "alg1", 3)[0].series
    exact = run(scenario_with(), "alg1", 3)[0].series
    np.testing.assert_array_equal(a["theta"][0], exact["theta"][0])  # θ̂(0): the same draw
    np.testing.assert_array_equal(b["theta"][0], exact["theta"][0])
    # the first step's state is the same in all three: its noise is the same draw, scaled
    noise_a, noise_b = a["q_meas"][0] - a["q"][0], b["q_meas"][0] - b["q"][0]
    np.testing.assert_allclose(noise_b, 10 * noise_a, rtol=1e-9)
    assert np.all(exact["q_meas"] == exact["q"])


def test_a_run_on_a_bench_arm_scores_the_true_state():
    sc = scenario_with(counts=2**17, velocity="difference", filter_order=2, cutoff_hz=30.0, delay=1)
    r = run(sc, "alg1", 0)[0]
    s, m = r.series, r.metrics
    assert m["truth_valid"] and not m["diverged"] and np.abs(s["qd_meas"] - s["qd"]).max() > 0
    assert m["rms_e"] < 0.1


@pytest.mark.parametrize(
    ("changes", "key"),
    [
        ({"sensing.position_noise": -1e-3}, "sensing.position_noise"),
        ({"sensing.counts": 0}, "sensing.counts"),
        ({"sensing.delay": 100_000}, "sensing.delay"),
        ({"sensing.filter_order": 1}, "sensing.cutoff_hz"),
        ({"sensing.filter_order": 2, "sensing.cutoff_hz": 80.0}, "sensing.cutoff_hz"),
        ({"sensing.velocity": "encoder"}, "sensing.velocity"),
    ],
)
def test_bad_sensing_values_are_refused_naming_the_key(changes, key):
    with pytest.raises(ScenarioError, match=key.replace(".", r"\.")):
        load_scenario(ARM / "circular.toml", changes)


def test_the_bench_scenarios_ship_and_the_report_states_their_sensing():
    from conftest import REPO

    from lbcl_mj.report.compare import sensing_words

    sc = load_scenario(REPO / "scenarios" / "realistic" / "arm_circular.toml")
    words = sensing_words(sc)
    assert "131072 counts" in words and "order 2 at 30 Hz" in words and "1 control step" in words

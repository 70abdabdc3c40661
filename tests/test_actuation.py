"""Actuation as on a real drive (sim/actuate.py): torque noise and delay, applied not believed."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from conftest import ARM, arm_scenario

from lbcl_mj.errors import ScenarioError
from lbcl_mj.runs import run
from lbcl_mj.scenario import load_scenario
from lbcl_mj.scenario.schema import ActuationConfig


def with_drive(**actuation):
    return dataclasses.replace(
        arm_scenario("circular", 4.0), actuation=ActuationConfig(**actuation)
    )


def test_by_default_the_motors_apply_the_command():
    s = run(arm_scenario("circular", 2.0), "alg1", 0)[0].series
    np.testing.assert_array_equal(s["tau_applied"], s["tau"])
    np.testing.assert_array_equal(s["u_applied"], s["u"])


def test_a_k_step_delay_applies_the_command_of_k_steps_ago():
    s = run(with_drive(delay=2), "alg1", 0)[0].series
    np.testing.assert_allclose(s["tau_applied"][2:], s["tau"][:-2], rtol=0, atol=1e-12)
    assert np.all(s["tau_applied"][:2] == 0.0)


def test_torque_noise_is_a_fraction_of_the_command_and_the_truth_follows_what_was_applied():
    r = run(with_drive(torque_noise=0.05), "alg1", 0)[0]
    s, m = r.series, r.metrics
    ratio = s["tau_applied"] / s["tau"] - 1.0
    assert 0.04 < np.std(ratio) < 0.06 and abs(np.mean(ratio)) < 0.01
    assert m["truth_valid"] and m["truth_residual_max"] < 1e-9  # q̈ = f + M⁻¹ τ_applied
    assert np.abs(s["u_applied"] - s["u"]).max() > 1e-3  # the controller did not know


def test_the_drive_noise_never_changes_theta0_or_the_sensing():
    a = run(with_drive(torque_noise=0.01), "alg1", 4)[0].series
    b = run(arm_scenario("circular", 4.0), "alg1", 4)[0].series
    np.testing.assert_array_equal(a["theta"][0], b["theta"][0])


@pytest.mark.parametrize(
    ("changes", "key"),
    [
        ({"actuation.torque_noise": -0.1}, "actuation.torque_noise"),
        ({"actuation.delay": 100_000}, "actuation.delay"),
    ],
)
def test_bad_actuation_values_are_refused_naming_the_key(changes, key):
    with pytest.raises(ScenarioError, match=key.replace(".", r"\.")):
        load_scenario(ARM / "circular.toml", changes)

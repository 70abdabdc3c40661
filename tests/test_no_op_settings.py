"""Settings that would do nothing are refused, naming the key and why (reliability class 1):
a cut-off with no filter, a velocity noise on a differenced velocity, a disturbance amplitude
with no disturbance, a sine at or above the control rate's Nyquist frequency, an event after
the run's last control step."""

from __future__ import annotations

import pytest

from lbcl_mj.errors import ScenarioError
from lbcl_mj.scenario import load_scenario

ARM = "arm/circular"
SINE = {"events.disturbance": "sine", "events.disturbance_torque": [0.1, 0.1]}


@pytest.mark.parametrize(
    ("changes", "key", "why"),
    [
        (
            {"sensing.cutoff_hz": 30.0},
            "sensing.cutoff_hz",
            "does nothing with sensing.filter_order = 0",
        ),
        (
            {"sensing.velocity": "difference", "sensing.velocity_noise": 0.01},
            "sensing.velocity_noise",
            "does nothing",
        ),
        ({"events.disturbance_torque": [0.1, 0.1]}, "events.disturbance_torque", "does nothing"),
        ({**SINE, "events.disturbance_hz": 50.0}, "events.disturbance_hz", "Nyquist"),
        ({**SINE, "events.disturbance_hz": 100.0}, "events.disturbance_hz", "Nyquist"),
        (
            {"events.payload_mass": 0.5, "events.payload_time": 99.995},
            "events.payload_time",
            "never be added",
        ),
        ({**SINE, "events.disturbance_start": 99.995}, "events.disturbance_start", "never act"),
    ],
)
def test_a_setting_that_would_do_nothing_is_refused(changes, key, why):
    with pytest.raises(ScenarioError, match=why) as info:
        load_scenario(ARM, changes)
    assert info.value.key == key


def test_the_same_settings_where_they_act_are_taken():
    load_scenario(ARM, {"sensing.filter_order": 2, "sensing.cutoff_hz": 30.0})
    load_scenario(ARM, {"sensing.velocity_noise": 0.01})
    load_scenario(ARM, {**SINE, "events.disturbance_hz": 49.0})
    load_scenario(ARM, {"events.payload_mass": 0.5, "events.payload_time": 99.99})

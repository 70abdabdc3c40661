"""Events during a run (sim/events.py): a payload the truth follows, a disturbance torque, the
drive's torque ripple, recovery after the event, and bad values refused at load."""

from __future__ import annotations

from pathlib import Path

import mujoco
import numpy as np
import pytest
from conftest import ARM, PAPER, arm_scenario

from lbcl_mj.errors import ScenarioError
from lbcl_mj.plant.mjcf import flatten
from lbcl_mj.plant.mujoco_plant import compile_model
from lbcl_mj.plant.payload import loaded_model
from lbcl_mj.runs import run
from lbcl_mj.scenario import load_scenario
from lbcl_mj.scoring.metrics import recovery_metrics, trailing_rms
from lbcl_mj.sim.events import disturbance

MODEL = Path(__file__).resolve().parents[1] / "models" / "scene_arm2dof.xml"


def payload(mass: float = 2.0, t: float = 2.0, **more):
    changes = {"sim.duration": 4.0, "events.payload_mass": mass, "events.payload_time": t}
    return load_scenario(ARM / "circular.toml", {**changes, **more})


def test_the_loaded_model_is_mujocos_own_compile_of_the_arm_with_a_child_point_mass():
    """The composite inertia (plant/payload.py) against MuJoCo compiling the mass as a body."""
    model = loaded_model(compile_model(MODEL).model, "forearm", 0.7, np.array([0.2, 0.03, 0.0]))
    body = (
        '<body name="payload" pos="0.2 0.03 0"><inertial pos="0 0 0" mass="0.7" '
        'diaginertia="1e-12 1e-12 1e-12"/></body><site name="tool"'
    )
    child = mujoco.MjModel.from_xml_string(flatten(MODEL).replace('<site name="tool"', body))
    plain = compile_model(MODEL).model
    for q in ([0.3, 0.7], [-1.0, 2.0], [2.5, -0.4]):
        M = {}
        for name, m in (("loaded", model), ("child", child), ("plain", plain)):
            d = mujoco.MjData(m)
            d.qpos[:], d.qvel[:] = q, [0.4, -0.9]
            mujoco.mj_forward(m, d)
            M[name] = np.zeros((2, 2))
            mujoco.mj_fullM(m, d, M[name])
            M[name + "_bias"] = d.qfrc_bias.copy()
        np.testing.assert_allclose(M["loaded"], M["child"], rtol=0, atol=1e-10)
        np.testing.assert_allclose(M["loaded_bias"], M["child_bias"], rtol=0, atol=1e-10)
        assert np.abs(M["loaded"] - M["plain"]).max() > 0.01  # the mass does change M(q)


def test_after_a_payload_change_the_truth_follows_the_loaded_arm():
    sc = payload()
    assert sc.events.payload_body == "forearm" and sc.events.payload_pos == [0.25, 0.0, 0.0]
    assert any("payload: 2 kg on body 'forearm'" in n for n in sc.notes)
    r = run(sc, "alg1", 0)[0]
    s, m = r.series, r.metrics
    k = int(np.searchsorted(s["t"], 2.0 - 1e-9))
    res = s["truth_residual"]
    assert res[:k].max() <= 1e-9 and res[k:].max() <= 1e-9  # before and after the change
    plain = run(load_scenario(ARM / "circular.toml", {"sim.duration": 4.0}), "alg1", 0)[0].series
    np.testing.assert_array_equal(s["f"][:k], plain["f"][:k])  # nothing before t
    assert np.abs(s["qd"][k + 5 :] - plain["qd"][k + 5 :]).max() > 1e-4  # then it moves
    assert m["event_t"] == 2.0 and m["event_f_before"] > 0
    gap = [np.linalg.norm(x["f"] - x["f_hat"], axis=1)[k : k + 50].mean() for x in (s, plain)]
    assert gap[0] > 1.5 * gap[1]  # f changed under f̂: the error jumps, the plain run's not


def test_a_payload_run_leaves_its_plant_unloaded_for_the_next_run():
    sc = payload(t=1.0, **{"sim.duration": 1.5})
    a = run(sc, "alg1", 0)[0].series
    b = run(sc, "alg1", 0)[0].series
    np.testing.assert_array_equal(a["q"], b["q"])


def test_the_disturbance_profiles_are_the_step_and_sine_they_say():
    sc = load_scenario(
        ARM / "circular.toml",
        {
            "events.disturbance": "sine",
            "events.disturbance_torque": [1.0, -0.5],
            "events.disturbance_start": 1.0,
            "events.disturbance_stop": 3.0,
            "events.disturbance_hz": 0.5,
        },
    )
    t = np.arange(0, 4, 0.01)
    d = disturbance(sc.events, t, 2)
    on = (t >= 1.0) & (t < 3.0)
    np.testing.assert_allclose(d[on, 0], np.sin(np.pi * (t[on] - 1.0)), atol=1e-15)
    np.testing.assert_allclose(d[on, 1], -0.5 * np.sin(np.pi * (t[on] - 1.0)), atol=1e-15)
    assert np.all(d[~on] == 0.0)


def test_a_disturbance_reaches_the_arm_past_the_motors_and_the_truth_check_holds():
    changes = {
        "sim.duration": 3.0,
        "events.disturbance": "step",
        "events.disturbance_torque": [0.8, 0.3],
        "events.disturbance_start": 1.0,
    }
    r = run(load_scenario(ARM / "circular.toml", changes), "alg1", 0)[0]
    s, m = r.series, r.metrics
    on = s["t"] >= 1.0 - 1e-9
    np.testing.assert_array_equal(s["tau_external"][on], np.broadcast_to([0.8, 0.3], (on.sum(), 2)))
    assert np.all(s["tau_external"][~on] == 0.0)
    assert m["truth_residual_max"] <= 1e-9  # q̈ = f + M⁻¹ (τ_applied + d)
    assert np.abs(s["u_applied"][on] - s["u"][on]).min() > 0.0  # the controller did not know


def test_the_paper_plant_takes_a_disturbance_too():
    changes = {
        "sim.duration": 2.0,
        "events.disturbance": "sine",
        "events.disturbance_torque": [0.5, 0.5],
    }
    r = run(load_scenario(PAPER / "f1_circular.toml", changes), "alg1", 0)[0]
    assert r.metrics["truth_residual_max"] <= 1e-9


def test_torque_ripple_follows_the_joint_position():
    sc = arm_scenario("circular", 2.0, actuation={"ripple": 0.05, "ripple_periods": 6.0})
    s = run(sc, "alg1", 0)[0].series
    expected = np.clip(s["tau"] * (1 + 0.05 * np.sin(6.0 * s["q"])), [-25, -12], [25, 12])
    np.testing.assert_allclose(s["tau_applied"], expected, rtol=0, atol=1e-12)


def test_recovery_is_the_first_window_after_the_event_back_within_20_percent():
    t = np.arange(0, 20, 0.01)
    err = np.where(t < 10, 0.1, np.where(t < 12, 1.0, 0.1))  # a 2 s burst at the event
    series = {"t": t, "f": err[:, None], "f_hat": np.zeros((len(t), 1)), "e": err[:, None]}
    m = recovery_metrics(series, 10.0)
    assert m["event_f_before"] == pytest.approx(0.1) and m["event_f_after"] == pytest.approx(0.1)
    assert m["event_f_peak"] == pytest.approx(1.0)
    # the 1-s window must hold 0.1 only (< 1.2 · 0.1): from t = 13 s on
    assert m["event_recovery_s"] == pytest.approx(3.0, abs=0.011)
    never = dict(series, f=np.where(t < 10, 0.1, 0.5)[:, None])
    assert recovery_metrics(never, 10.0)["event_recovery_s"] is None
    np.testing.assert_allclose(trailing_rms(t, np.ones((len(t), 1)), 1.0), 1.0)
    assert m["event_first_dip_s"] == m["event_recovery_s"] == m["event_settled_s"]
    assert m["event_nothing_to_recover"]  # f̂ ≡ 0 here: the error before is f̂ ≡ 0's


def test_settling_is_staying_within_20_percent_to_the_end_not_the_first_dip():
    """A dip back at 13 s, a relapse from 15 to 17 s, back for good from 18 s: the first dip
    is 3 s after the event, settling 8 s; a run that ends outside never settled."""
    t = np.arange(0, 30, 0.01)
    err = np.where((t >= 10) & (t < 12) | (t >= 15) & (t < 17), 1.0, 0.1)
    f = np.full(len(t), 1.0)  # f̂ learned: the error before (0.1) is far below f̂ ≡ 0's (1)
    series = {"t": t, "f": f[:, None], "f_hat": (f - err)[:, None], "e": err[:, None]}
    m = recovery_metrics(series, 10.0)
    assert m["event_first_dip_s"] == pytest.approx(3.0, abs=0.011)
    assert m["event_settled_s"] == pytest.approx(8.0, abs=0.011)
    assert m["event_nothing_to_recover"] is False
    late = np.where((t >= 10) & (t < 12) | (t >= 29), 1.0, 0.1)
    series["f_hat"] = (f - late)[:, None]
    m = recovery_metrics(series, 10.0)
    assert m["event_first_dip_s"] == pytest.approx(3.0, abs=0.011) and m["event_settled_s"] is None


@pytest.mark.parametrize(
    ("changes", "key"),
    [
        ({"events.payload_mass": -1.0}, "events.payload_mass"),
        ({"events.payload_mass": 1.0, "events.payload_time": 500.0}, "events.payload_time"),
        ({"events.payload_mass": 1.0, "events.payload_body": "hand"}, "events.payload_body"),
        ({"events.payload_mass": 1.0, "events.payload_pos": [0.1, 0.0]}, "events.payload_pos"),
        ({"events.disturbance": "step"}, "events.disturbance_torque"),
        ({"events.disturbance": "ramp"}, "events.disturbance"),
        (
            {"events.disturbance": "step", "events.disturbance_torque": [1.0]},
            "events.disturbance_torque",
        ),
        ({"actuation.ripple": -0.1}, "actuation.ripple"),
        ({"actuation.ripple_periods": 0.0}, "actuation.ripple_periods"),
    ],
)
def test_bad_event_values_are_refused_naming_the_key(changes, key):
    with pytest.raises(ScenarioError, match=key.replace(".", r"\.")):
        load_scenario(ARM / "circular.toml", changes)


def test_a_payload_on_the_paper_plant_is_refused():
    with pytest.raises(ScenarioError, match=r"events\.payload_mass.*rigid-body"):
        load_scenario(PAPER / "f1_circular.toml", {"events.payload_mass": 1.0})


def test_the_compare_report_states_the_events_and_tabulates_the_recovery():
    from lbcl_mj.report.compare import _event_lines, events_words

    sc = payload(t=2.0)
    runs = {law: [run(sc, law, 0)[0].metrics] for law in ("alg1", "baseline")}
    words = events_words(sc)
    assert "a payload of 2 kg on body 'forearm' at [0.25, 0.0, 0.0] m from t = 2 s" in words
    lines = "\n".join(_event_lines(sc, runs))
    assert "## After the event at t = 2 s" in lines
    assert "| settled (within 20 % to the end) |" in lines and "| first dip within 20 % |" in lines
    plain = load_scenario(ARM / "circular.toml")
    assert events_words(plain) == "Events: none."
    nominal = {"alg1": [run(arm_scenario("circular", 1.0), "alg1", 0)[0].metrics]}
    assert _event_lines(plain, nominal) == []


def test_a_payload_on_a_missing_body_exits_2_with_one_line_naming_the_key(tmp_path, capsys):
    from lbcl_mj.cli import main

    text = (ARM / "circular.toml").read_text()
    text = text.replace("../../models/", (ARM.parents[1] / "models").as_posix() + "/")
    path = tmp_path / "bad.toml"
    path.write_text(text + '\n[events]\npayload_mass = 1.0\npayload_body = "gripper"\n')
    assert main(["run", str(path), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "events.payload_body" in err[0] and "'gripper'" in err[0]
    assert not (tmp_path / "o").exists()

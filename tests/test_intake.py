"""Model intake: every element the truth cannot describe is refused at load, in one line naming
it (exit 2, nothing written); gear, actuator order and the physics step are taken as given."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest
from conftest import REPO

from lbcl_mj.cli import main
from lbcl_mj.errors import ScenarioError
from lbcl_mj.runs import run
from lbcl_mj.scenario import load_scenario

ARM = (REPO / "models" / "arm2dof.xml").read_text()
SCENE = (REPO / "models" / "scene_arm2dof.xml").read_text()
CIRCULAR = (REPO / "scenarios" / "arm" / "circular.toml").read_text()


def arm_files(
    tmp_path: Path,
    arm: str = ARM,
    scene: str = SCENE,
    scenario: str = CIRCULAR,
    duration: float = 1.0,
) -> Path:
    """An edited copy of the arm, its scene and the circular scenario; the scenario's path."""
    (tmp_path / "arm2dof.xml").write_text(arm)
    (tmp_path / "scene.xml").write_text(scene)
    text = scenario.replace("../../models/scene_arm2dof.xml", "scene.xml")
    path = tmp_path / "s.toml"
    path.write_text(text.replace("duration = 100.0", f"duration = {duration}"))
    return path


def edit(old: str, new: str, text: str = ARM) -> str:
    assert old in text, old
    return text.replace(old, new)


MOTOR = '<motor name="elbow" joint="elbow" gear="1" ctrlrange="-12 12"/>'
ELBOW = '<joint name="elbow" damping="0.015"/>'
POST = (
    '<geom name="post" type="box" pos="0.45 0.1 0" size="0.02 0.02 0.1" contype="1" '
    'conaffinity="1"/>'
)  # a world geom in the forearm's plane of motion
TOUCHING = edit(
    "<worldbody>",
    "<worldbody>" + POST,
    edit(
        '<geom name="forearm" class="link"',
        '<geom name="forearm" class="link" contype="1" conaffinity="1"',
    ),
)
REFUSED = {
    "unactuated joint": (edit(MOTOR, ""), "joint 'elbow' has no actuator"),
    "two motors": (
        edit(MOTOR, MOTOR + '<motor name="extra" joint="elbow"/>'),
        "joint 'elbow' has two motors",
    ),
    "ball joint": (
        edit(ELBOW, '<joint name="elbow" type="ball"/>'),
        "joint 'elbow' is a ball joint",
    ),
    "non-motor actuator": (
        edit(MOTOR, '<position name="elbow" joint="elbow" kp="10"/>'),
        "actuator 'elbow' is not a <motor>",
    ),
    "frictionloss": (
        edit(ELBOW, '<joint name="elbow" damping="0.015" frictionloss="0.1"/>'),
        "joint 'elbow' has frictionloss",
    ),
    "contacts": (TOUCHING, "geom 'post' and geom 'forearm' can collide"),
    "tendon": (
        edit(
            "</actuator>",
            '</actuator><tendon><fixed name="coupling">'
            '<joint joint="shoulder" coef="1"/></fixed></tendon>',
        ),
        "tendon 'coupling'",
    ),
    "equality": (
        edit(
            "</actuator>",
            '</actuator><equality><joint name="tie" joint1="shoulder" joint2="elbow"/></equality>',
        ),
        "equality constraint 'tie'",
    ),
    "gravity compensation": (
        edit(
            '<body name="forearm" pos="0.30 0 0">',
            '<body name="forearm" pos="0.30 0 0" gravcomp="1">',
        ),
        "body 'forearm' has gravcomp",
    ),
    "two chains": (
        edit(
            "</worldbody>",
            '<body name="loose" pos="1 0 0"><joint name="slider" '
            'type="slide"/><geom size="0.01" contype="0" conaffinity="0" mass="1"/>'
            "</body></worldbody>",
        ).replace("</actuator>", '<motor joint="slider"/></actuator>'),
        "bodies 'upper_arm' and 'loose' start two separate chains",
    ),
    "friction numeric alone": (
        edit('<numeric name="coulomb_velocity" data="0.05"/>', ""),
        'numeric name="coulomb_velocity"',
    ),
}


@pytest.mark.parametrize("what", list(REFUSED))
def test_refused_elements_exit_2_naming_them(tmp_path, capsys, what):
    arm, words = REFUSED[what]
    out = tmp_path / "out"
    assert main(["run", str(arm_files(tmp_path, arm)), "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and words in err[0] and "plant.model" in err[0], err
    assert not out.exists()


def test_the_contact_check_finds_the_pair_mujoco_would_test(tmp_path):
    """The refused pair is one MuJoCo really collides: placed on top of each other, contacts."""
    import mujoco

    (tmp_path / "a.xml").write_text(TOUCHING)
    from lbcl_mj.plant.intake import contact_pairs

    m = mujoco.MjModel.from_xml_path(str(tmp_path / "a.xml"))
    pairs = {
        tuple(sorted(mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_GEOM, g) for g in p))
        for p in contact_pairs(m)
    }
    assert pairs == {("forearm", "post")}
    d = mujoco.MjData(m)
    hits = []
    for elbow in np.linspace(-np.pi, np.pi, 73):  # swing the forearm through the post
        d.qpos[:] = [0.0, elbow]
        mujoco.mj_forward(m, d)
        hits.append(d.ncon)
    assert max(hits) > 0


def test_parent_and_child_geoms_are_not_a_contact_pair(tmp_path):
    """MuJoCo filters a body against its parent: the shoulder housing and the forearm (bodies
    upper_arm, forearm) never collide, so the intake must not refuse them."""
    import mujoco

    from lbcl_mj.plant.intake import contact_pairs

    arm = edit(
        '<geom name="shoulder_housing" class="joint_housing"/>',
        '<geom name="shoulder_housing" class="joint_housing" contype="1" conaffinity="1"/>',
        edit(
            '<geom name="forearm" class="link"',
            '<geom name="forearm" class="link" contype="1" conaffinity="1"',
        ),
    )
    (tmp_path / "a.xml").write_text(arm)
    m = mujoco.MjModel.from_xml_path(str(tmp_path / "a.xml"))
    assert contact_pairs(m) == []
    d = mujoco.MjData(m)
    for elbow in np.linspace(-np.pi, np.pi, 73):
        d.qpos[:] = [0.0, elbow]
        mujoco.mj_forward(m, d)
        assert d.ncon == 0


@pytest.mark.parametrize(
    ("change", "key", "words"),
    [
        (
            ("[initial]\nq = [0.8, -0.2]", "[initial]\nq = [0.8, -0.2, 0.1]"),
            "initial.q",
            "expected 2 values, one per joint of scene.xml ('shoulder', 'elbow')",
        ),
        (
            ("amplitude = [0.7, 0.7] ", "amplitude = [0.7, 0.7, 0.1] "),
            "reference.amplitude",
            "expected 2 values",
        ),
        (
            ("offtraj_low = -1.0", "offtraj_low = [-1.0, -1.0]"),
            "metrics.offtraj_low",
            "expected one number or 4",
        ),
        (("physics_dt = 0.001", "physics_dt = 0.003"), "sim.physics_dt", "must divide"),
    ],
)
def test_per_joint_lists_and_the_physics_step_are_checked_against_the_model(
    tmp_path, change, key, words
):
    path = arm_files(tmp_path, scenario=CIRCULAR.replace(*change))
    with pytest.raises(ScenarioError, match=re.escape(words)) as info:
        load_scenario(path)
    assert f"'{key}'" in str(info.value)


def test_a_reference_leaving_the_joint_range_is_refused(tmp_path):
    limited = edit(ELBOW, '<joint name="elbow" damping="0.015" range="-0.5 0.5"/>')
    text = CIRCULAR.replace("q = [0.8, -0.2]", "q = [0.8, 0.0]")
    text = text.replace("offtraj_low = -1.0", "offtraj_low = [-1.0, -0.4, -1.0, -1.0]")
    text = text.replace("offtraj_high = 1.0", "offtraj_high = [1.0, 0.4, 1.0, 1.0]")
    words = r"reference.amplitude.*leaves joint 'elbow''s range \[-0.5, 0.5\]: it reaches 0.50"
    with pytest.raises(ScenarioError, match=words + r"\d* at t = 1.02 s"):
        load_scenario(arm_files(tmp_path, limited, scenario=text, duration=100.0))
    with pytest.raises(ScenarioError, match=r"'metrics.offtraj_low': -1 leaves joint 'elbow'"):
        load_scenario(
            arm_files(
                tmp_path, limited, scenario=CIRCULAR.replace("q = [0.8, -0.2]", "q = [0.8, 0.0]")
            )
        )


def test_the_models_physics_step_and_integrator_are_kept_and_said(tmp_path, capsys):
    scene = edit(
        'timestep="0.001" integrator="Euler"', 'timestep="0.002" integrator="implicitfast"', SCENE
    )
    text = CIRCULAR.replace(
        "physics_dt = 0.001   # MuJoCo step [s], set here so the model file "
        'cannot change it\nintegrator = "Euler"\n',
        "",
    )
    path = arm_files(tmp_path, scene=scene, scenario=text)
    sc = load_scenario(path)
    assert (sc.sim.physics_dt, sc.sim.integrator) == (0.002, "implicitfast")
    assert "both from the model file scene.xml" in sc.notes[0]
    assert main(["run", str(path), "--out", str(tmp_path / "o")]) == 0
    assert "implicitfast at 2 ms, 5 steps per control step" in capsys.readouterr().err
    result, _ = run(sc, "alg1", 0)
    assert result.metrics["truth_residual_max"] <= 1e-9  # q̈ of the implicit step is checked too


def test_gear_and_actuator_order_do_not_change_f_or_the_run(tmp_path):
    """The same arm with the motors listed elbow first, gears 3 and −2.5 and ctrlrange divided
    by them: the same joint-torque limits, so the same run (to round-off of τ/g·g)."""
    geared = edit(
        '<motor name="shoulder" joint="shoulder" gear="1" ctrlrange="-25 25"/>  '
        "<!-- N m -->\n    " + MOTOR,
        '<motor name="elbow" joint="elbow" gear="-2.5" ctrlrange="-4.8 4.8"/>\n    '
        '<motor name="shoulder" joint="shoulder" gear="3" ctrlrange="-8.333333333333334'
        ' 8.333333333333334"/>',
    )
    base = load_scenario(
        arm_files(tmp_path / "a" if (tmp_path / "a").mkdir() is None else 0, duration=2.0)
    )
    other = load_scenario(
        arm_files(tmp_path / "b" if (tmp_path / "b").mkdir() is None else 0, geared, duration=2.0)
    )
    a, _ = run(base, "alg1", 0)
    b, _ = run(other, "alg1", 0)
    for key in ("q", "qd", "tau", "u", "f", "f_hat", "theta"):
        np.testing.assert_allclose(b.series[key], a.series[key], rtol=0, atol=1e-9, err_msg=key)
    assert b.metrics["truth_residual_max"] <= 1e-9


def test_without_friction_numerics_there_is_no_coulomb_term(tmp_path):
    bare = edit(
        '<numeric name="coulomb_friction" data="0.03 0.02"/>',
        "",
        edit('<numeric name="coulomb_velocity" data="0.05"/>', ""),
    )
    sc = load_scenario(arm_files(tmp_path, bare))
    result, _ = run(sc, "alg1", 0)
    assert result.metrics["truth_valid"] and not result.diverged
    from lbcl_mj.plant import ArmTruth

    truth = ArmTruth(tmp_path / "scene.xml")
    assert truth.friction is None and truth.native is None
    qd = np.array([0.4, -0.3])
    np.testing.assert_array_equal(truth.passive_torque(np.zeros(2), qd), truth.damping * qd)


def test_joint_springs_are_in_the_truth_and_check_truth_proves_it(tmp_path):
    from lbcl_mj.plant.check import check_random_states
    from lbcl_mj.studies.check_truth import check_along_run

    sprung = edit(ELBOW, '<joint name="elbow" damping="0.015" stiffness="3.0" springref="0.4"/>')
    arm_files(tmp_path, sprung)
    scene = tmp_path / "scene.xml"
    assert check_random_states(scene, n_states=50).residual <= 1e-9
    assert check_along_run(scene, duration=1.0)[0].residual <= 1e-9
    from lbcl_mj.plant import ArmTruth

    truth = ArmTruth(scene)
    q, qd = np.array([0.0, 1.0]), np.zeros(2)
    np.testing.assert_allclose(truth.passive_torque(q, qd)[1], 3.0 * (1.0 - 0.4), rtol=1e-12)


def test_every_problem_is_refused_at_once_with_its_fix(tmp_path, capsys):
    """A menagerie-style arm: a position servo, frictionloss, a tendon, an unactuated finger
    and an unnamed colliding geom — one message, every element named, each with its fix."""
    arm = edit(
        MOTOR,
        '<position name="elbow" joint="elbow" kp="10" forcerange="-9 9" ctrlrange="-2 2"/>',
    )
    arm = edit(ELBOW, '<joint name="elbow" damping="0.015" frictionloss="0.1"/>', arm)
    arm = edit(
        '<site name="tool"',
        '<body name="finger" pos="0.25 0 0"><joint type="slide" axis="1 0 0" range="0 0.02"/>'
        '<geom type="sphere" size="0.01" mass="0.01" contype="1" conaffinity="1"/>'
        '</body><site name="tool"',
        arm,
    )
    arm = edit(
        "</actuator>",
        '</actuator><tendon><fixed><joint joint="shoulder" coef="1"/></fixed></tendon>',
        arm,
    )
    arm = edit("<worldbody>", "<worldbody>" + POST, arm)
    out = tmp_path / "out"
    assert main(["run", str(arm_files(tmp_path, arm)), "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "problems, all to fix: (1)" in err[0]
    text = err[0]
    for words in (
        "tendon 0 is not supported",  # unnamed: by its index
        "actuator 'elbow' is not a <motor>",
        '<motor joint="elbow" ctrlrange="-9 9"/>',  # the fix, with the servo's force limit
        "joint 'elbow' has frictionloss",
        '<numeric name="coulomb_friction" data="0 0.1 0"/>',
        "joint 2 of body 'finger' has no actuator",  # unnamed: by its body
        "or remove the subtree it is in",
        "geom 'post' and geom 6 of body 'finger' can collide",
    ):
        assert words in text, words
    assert not out.exists()


@pytest.mark.parametrize(
    ("ctrlrange", "words"),
    [("-3.07 -0.07", "excludes 0"), ("-2.9 2.9", "is its joint's position range")],
)
def test_a_motor_range_that_cannot_be_a_torque_limit_is_refused(tmp_path, capsys, ctrlrange, words):
    arm = edit(ELBOW, '<joint name="elbow" damping="0.015" range="-2.9 2.9"/>')
    arm = edit(MOTOR, f'<motor name="elbow" joint="elbow" gear="1" ctrlrange="{ctrlrange}"/>', arm)
    assert main(["run", str(arm_files(tmp_path, arm)), "--out", str(tmp_path / "o")]) == 2
    assert words in capsys.readouterr().err

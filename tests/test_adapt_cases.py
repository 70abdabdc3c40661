"""``adapt`` on the cases published arms showed, each in a model written for the test: a second
arm whose gripper hangs from a jointless hand (removed once, with its arm), a servo's
forcerange before its gear, a negative gear, asset files loaded from wherever the output goes,
a result the arm intake refuses (two chains), a model without actuators, a fragment read in
degrees, a light that targets a removed body."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from lbcl_mj.cli import main
from lbcl_mj.errors import ModelError
from lbcl_mj.plant.adapt import adapt
from lbcl_mj.plant.intake import inspect_arm, torque_limits


def _link(name: str, joint: str, inner: str = "", extra: str = "") -> str:
    return (
        f'<body name="{name}" pos="0 0 0.3"><joint name="{joint}" axis="0 1 0" {extra}/>'
        f'<geom type="capsule" fromto="0 0 0 0 0 0.3" size="0.03" mass="1"/>{inner}</body>'
    )


HAND = (  # a jointless hand holding two fingers on slide joints
    '<body name="{p}hand" pos="0 0 0.3"><geom type="box" size="0.04 0.04 0.02" mass="0.3"/>'
    '<body name="{p}finger_l"><joint name="{p}fl" type="slide" axis="1 0 0" range="0 0.04"/>'
    '<geom type="box" size="0.01 0.01 0.03" mass="0.05"/></body>'
    '<body name="{p}finger_r"><joint name="{p}fr" type="slide" axis="-1 0 0" range="0 0.04"/>'
    '<geom type="box" size="0.01 0.01 0.03" mass="0.05"/></body></body>'
)


def _two_arms() -> str:
    left = _link("l1", "lj1", _link("l2", "lj2"))
    right = _link("r1", "rj1", _link("r2", "rj2", HAND.format(p="r_")))
    motors = "".join(
        f'<motor joint="{j}" ctrlrange="-10 10" ctrllimited="true"/>'
        for j in ("lj1", "lj2", "rj1", "rj2", "r_fl", "r_fr")
    )
    return (
        '<mujoco><compiler angle="radian"/><worldbody>'
        f'<body name="base_l" pos="-0.5 0 0">{left}</body>'
        f'<body name="base_r" pos="0.5 0 0">{right}</body>'
        f"</worldbody><actuator>{motors}</actuator></mujoco>"
    )


def _write(tmp_path, name: str, xml: str):
    path = tmp_path / name
    path.write_text(xml)
    return path


def test_a_gripper_under_a_removed_arm_is_removed_once_with_it(tmp_path):
    path = _write(tmp_path, "two_arms.xml", _two_arms())
    result = adapt(path, joints=["lj1", "lj2"])  # the right arm and its fingers go
    removed = [c for c in result.changes if c.startswith("removed body")]
    assert removed == ["removed body 'r1' and its subtree (joints off the chain)"]
    m = mujoco.MjModel.from_xml_string(result.xml)
    assert m.njnt == 2 and m.nu == 2 and not result.refused


def test_fingers_with_motors_of_their_own_are_left_off_the_chain_and_the_hand_kept(tmp_path):
    arm = _link("b1", "j1", _link("b2", "j2", HAND.format(p="")))
    motors = "".join(
        f'<motor joint="{j}" ctrlrange="-10 10" ctrllimited="true"/>'
        for j in ("j1", "j2", "fl", "fr")
    )
    xml = f"<mujoco><worldbody>{arm}</worldbody><actuator>{motors}</actuator></mujoco>"
    result = adapt(_write(tmp_path, "hand.xml", xml))
    assert "joints 'fl', 'fr' branch off below the chain's last joint" in result.changes[0]
    m = mujoco.MjModel.from_xml_string(result.xml)
    joints = [mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_JOINT, j) for j in range(m.njnt)]
    assert joints == ["j1", "j2"] and m.nu == 2 and not result.refused
    assert mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "hand") >= 0  # its mass kept


def test_two_chains_are_refused_with_exit_2_and_the_file_is_still_written(tmp_path, capsys):
    xml = _two_arms().replace('<motor joint="r_fl"', '<motor joint="r_fl" name="x"')
    path = _write(tmp_path, "two_arms.xml", xml)
    out = tmp_path / "out" / "adapted.xml"
    assert main(["adapt", str(path), "-o", str(out)]) == 2  # both arms kept: two chains
    err = capsys.readouterr().err
    assert "a run would refuse it" in err and out.is_file()
    # each chain's --joints, its hand's fingers left off
    assert (
        "choose one chain with --joints — 'base_l': --joints lj1,lj2; 'base_r': --joints rj1,rj2"
        in err
    )
    with pytest.raises(ModelError):
        inspect_arm(mujoco.MjModel.from_xml_path(str(out)), out)


SERVO = (
    '<mujoco><compiler angle="radian"/><worldbody>{links}</worldbody><actuator>'
    '<position joint="j1" kp="50" gear="{g1}" forcerange="-5 5" forcelimited="true"/>'
    '<position joint="j2" kp="50" gear="{g2}"/></actuator></mujoco>'
)


def test_forcerange_is_before_the_gear_and_a_negative_gear_is_taken(tmp_path):
    links = _link("b1", "j1", _link("b2", "j2", extra='actuatorfrcrange="-20 20"'))
    path = _write(tmp_path, "servo.xml", SERVO.format(links=links, g1=10, g2=-4))
    result = adapt(path)
    text = "\n".join(result.changes)
    assert "ctrlrange [-5, 5] from the actuator's forcerange (joint torque [-50, 50]" in text
    assert "ctrlrange [-5, 5] from the joint's actuatorfrcrange (joint torque [-20, 20]" in text
    m = mujoco.MjModel.from_xml_string(result.xml)
    lo, hi = torque_limits(m)
    np.testing.assert_allclose(lo, [-50, -20])
    np.testing.assert_allclose(hi, [50, 20])
    assert not result.refused


OBJ = "v 0 0 0\nv 0.05 0 0\nv 0 0.05 0\nv 0 0 0.05\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n"


def _textured_arm(folder, assets: str):
    """A two-link arm in ``folder/arm.xml`` with a mesh and a texture file in ``folder/assets``
    (its meshdir and texturedir)."""
    import matplotlib.image

    (folder / assets).mkdir(parents=True)
    (folder / assets / "tip.obj").write_text(OBJ)
    matplotlib.image.imsave(folder / assets / "skin.png", np.ones((4, 4, 3)))
    links = _link("b1", "j1", _link("b2", "j2", '<geom type="mesh" mesh="tip" material="m"/>'))
    xml = (
        f'<mujoco><compiler angle="radian" meshdir="{assets}" texturedir="{assets}"/><asset>'
        '<mesh name="tip" file="tip.obj"/><texture name="t" type="2d" file="skin.png"/>'
        f'<material name="m" texture="t"/></asset><worldbody>{links}</worldbody><actuator>'
        '<motor joint="j1" ctrlrange="-9 9"/><motor joint="j2" ctrlrange="-9 9"/>'
        "</actuator></mujoco>"
    )
    return _write(folder, "arm.xml", xml)


def test_asset_files_load_from_the_outputs_folder_with_no_machine_path(tmp_path):
    path = _textured_arm(tmp_path / "robot", "assets")
    out = tmp_path / "elsewhere" / "deep" / "arm_adapted.xml"
    assert main(["adapt", str(path), "-o", str(out)]) == 0
    written = out.read_text()
    assert str(tmp_path) not in written  # relative: no machine path
    m = mujoco.MjModel.from_xml_path(str(out))  # compiles where it was written
    assert m.nmesh == 1 and m.ntex == 1
    moved = tmp_path / "moved"  # and moves with its folder's place relative to the assets
    (tmp_path / "elsewhere").rename(moved)
    assert mujoco.MjModel.from_xml_path(str(moved / "deep" / "arm_adapted.xml")).nmesh == 1


def test_a_model_without_actuators_gets_motors_from_the_torque_limit_or_is_refused(tmp_path):
    links = _link("b1", "j1", _link("b2", "j2"))
    path = _write(tmp_path, "bare.xml", f"<mujoco><worldbody>{links}</worldbody></mujoco>")
    with pytest.raises(ModelError, match="--torque-limit"):
        adapt(path)  # nothing is driven: no chain to find
    with pytest.raises(ModelError, match="joint 'j1' has no actuator: give --torque-limit"):
        adapt(path, joints=["j1", "j2"])
    result = adapt(path, joints=["j1", "j2"], torque_limit=12.0)
    m = mujoco.MjModel.from_xml_string(result.xml)
    assert m.nu == 2 and not result.refused
    np.testing.assert_allclose(torque_limits(m)[1], [12, 12])
    # --torque-limit alone: every hinge and slide, less a hand's fingers, gets a motor
    hand = _link("b1", "j1", _link("b2", "j2", HAND.format(p="")))
    path = _write(tmp_path, "bare_hand.xml", f"<mujoco><worldbody>{hand}</worldbody></mujoco>")
    result = adapt(path, torque_limit=12.0)
    m = mujoco.MjModel.from_xml_string(result.xml)
    assert m.njnt == 2 and m.nu == 2 and not result.refused
    np.testing.assert_allclose(torque_limits(m)[1], [12, 12])
    assert "every hinge and slide joint (--torque-limit)" in result.changes[0]


def test_a_fragment_read_in_degrees_is_warned_of(tmp_path):
    links = _link("b1", "j1", _link("b2", "j2", extra='range="-2.4 2.4"'), 'range="-2.4 2.4"')
    xml = (
        f"<mujoco><worldbody>{links}</worldbody><actuator><motor joint='j1' ctrlrange='-9 9'/>"
        "<motor joint='j2' ctrlrange='-9 9'/></actuator></mujoco>"
    )
    path = _write(tmp_path, "fragment.xml", xml)
    (warning,) = adapt(path).warnings
    assert "degrees" in warning and '<compiler angle="radian"/>' in warning
    radians = _write(
        tmp_path, "radians.xml", xml.replace("<mujoco>", '<mujoco><compiler angle="radian"/>')
    )
    assert adapt(radians).warnings == ()


def test_a_light_on_a_removed_body_goes_with_it(tmp_path):
    xml = _two_arms().replace(
        "</worldbody>",
        '<light name="spot" mode="targetbody" target="r_finger_l"/>'
        '<light name="kept" mode="targetbody" target="l2"/></worldbody>',
    )
    path = _write(tmp_path, "lit.xml", xml)
    result = adapt(path, joints=["lj1", "lj2"])
    assert "removed light 'spot' (it targets the removed body 'r_finger_l')" in result.changes
    m = mujoco.MjModel.from_xml_string(result.xml)
    assert m.nlight == 1 and m.nu == 2 and not result.refused


def test_copied_assets_make_the_output_stand_alone(tmp_path):
    import shutil

    path = _textured_arm(tmp_path / "robot", "meshes")
    out = tmp_path / "out" / "arm_adapted.xml"
    assert main(["adapt", str(path), "-o", str(out), "--copy-assets"]) == 0
    assert (tmp_path / "out" / "assets" / "tip.obj").is_file()
    assert (tmp_path / "out" / "assets" / "skin.png").is_file()
    shutil.rmtree(tmp_path / "robot")  # the original and its assets gone
    moved = tmp_path / "anywhere"
    (tmp_path / "out").rename(moved)
    m = mujoco.MjModel.from_xml_path(str(moved / "arm_adapted.xml"))
    assert m.nmesh == 1 and m.ntex == 1
    assert str(tmp_path) not in (moved / "arm_adapted.xml").read_text()


def test_the_output_defaults_beside_the_name_and_never_overwrites_the_input(tmp_path, monkeypatch):
    import shutil

    from conftest import REPO

    model = tmp_path / "servo_arm.xml"
    shutil.copy(REPO / "tests" / "data" / "published" / "servo_arm.xml", model)
    before = model.read_bytes()
    monkeypatch.chdir(tmp_path)
    assert main(["adapt", "servo_arm.xml"]) == 0
    assert (tmp_path / "servo_arm_adapted.xml").is_file()
    assert main(["adapt", "servo_arm.xml", "-o", "servo_arm.xml"]) == 2
    assert model.read_bytes() == before


def test_an_included_file_is_never_overwritten(tmp_path, monkeypatch):
    import shutil

    from conftest import REPO

    for name in ("scene_arm2dof.xml", "arm2dof.xml"):  # the scene includes the arm
        shutil.copy(REPO / "models" / name, tmp_path / name)
    sub = tmp_path / "sub"
    sub.mkdir()
    before = (tmp_path / "arm2dof.xml").read_bytes()
    monkeypatch.chdir(tmp_path)
    for out in ("arm2dof.xml", "sub/../arm2dof.xml", "sub/../scene_arm2dof.xml"):
        assert main(["adapt", "scene_arm2dof.xml", "-o", out]) == 2
    assert (tmp_path / "arm2dof.xml").read_bytes() == before
    assert main(["adapt", "scene_arm2dof.xml", "-o", "sub/arm_adapted.xml"]) == 0


def test_a_floating_base_and_a_ball_joint_in_the_way_are_welded_and_the_result_checks(tmp_path):
    """A free joint on the base and a ball joint between two chain hinges (reliability class
    4): the old advice — name them with --joints — led to a model the intake refuses (a chain
    is of hinges and slides). adapt welds both, says so, warns of the locked ball, and its
    output passes the truth check."""
    from lbcl_mj.studies.check_truth import check_truth

    model = tmp_path / "floating.xml"
    model.write_text(
        '<mujoco><worldbody><body name="base" pos="0 0 0.1"><freejoint/>'
        '<geom type="box" size="0.05 0.05 0.05" mass="2"/>'
        + _link("upper", "j1", '<body name="wrist" pos="0 0 0.3"><joint name="ball" type="ball"/>'
                '<geom type="sphere" size="0.02" mass="0.1"/>' + _link("fore", "j2") + "</body>")
        + "</body></worldbody><actuator>"
        '<motor joint="j1" ctrlrange="-5 5" ctrllimited="true"/>'
        '<motor joint="j2" ctrlrange="-5 5" ctrllimited="true"/></actuator></mujoco>'
    )  # fmt: skip
    out = adapt(model, out_dir=tmp_path)
    words = " ".join(out.changes)
    assert "welded free joint (a floating base) '(unnamed, of body base)'" in words
    assert "welded ball joint 'ball'" in words
    assert any("ball joint 'ball' in the chain's way is welded" in w for w in out.warnings)
    adapted = tmp_path / "adapted.xml"
    adapted.write_text(out.xml)
    m = mujoco.MjModel.from_xml_path(str(adapted))
    assert out.refused == "" and m.njnt == 2 and inspect_arm(m, adapted).n == 2  # taken
    rand, along, _gap = check_truth(adapted, states=50, duration=1.0)
    assert rand.residual < 1e-9 and along.residual < 1e-9  # the truth describes it


def test_a_static_body_before_the_arm_is_refused_by_the_intake_and_removed_by_adapt(tmp_path):
    """Pinocchio's MJCF parser reads only the world's first body tree: a table first would
    leave the truth with no joints."""
    table = '<body name="table" pos="0 1 0"><geom type="box" size="0.1 0.1 0.1" mass="5"/></body>'
    xml = (
        f"<mujoco><worldbody>{table}{_link('b1', 'j1', _link('b2', 'j2'))}</worldbody><actuator>"
        '<motor joint="j1" ctrlrange="-9 9" ctrllimited="true"/>'
        '<motor joint="j2" ctrlrange="-9 9" ctrllimited="true"/></actuator></mujoco>'
    )
    path = _write(tmp_path, "table_first.xml", xml)
    with pytest.raises(ModelError, match="body 'table', the world's first body, holds no joint"):
        inspect_arm(mujoco.MjModel.from_xml_path(str(path)), path)
    result = adapt(path)
    assert "removed static body 'table'" in " ".join(result.changes) and not result.refused
    out = _write(tmp_path, "adapted.xml", result.xml)
    from lbcl_mj.plant.truth import pinocchio_model

    assert pinocchio_model(out).nv == 2  # the truth sees the arm


def test_a_fragment_that_refers_to_its_scene_compiles_without_what_adapt_removes(tmp_path):
    """An equality constraint on the scene's mocap body: MuJoCo cannot compile the file alone;
    adapt removes it (as it removes every equality) and says so."""
    links = _link("b1", "j1", _link("b2", "j2"))
    xml = (
        f"<mujoco><worldbody>{links}</worldbody><equality><weld body1='scene_mocap' "
        "body2='b2'/></equality><actuator><motor joint='j1' ctrlrange='-9 9' "
        "ctrllimited='true'/><motor joint='j2' ctrlrange='-9 9' ctrllimited='true'/>"
        "</actuator></mujoco>"
    )
    path = _write(tmp_path, "fragment.xml", xml)
    with pytest.raises(ValueError):
        mujoco.MjModel.from_xml_path(str(path))
    result = adapt(path)
    assert "removed equality constraint '(unnamed)'" in result.changes
    assert any("cannot compile the file as it is" in w for w in result.warnings)
    m = mujoco.MjModel.from_xml_string(result.xml)
    assert m.njnt == 2 and m.neq == 0 and not result.refused
    broken = _write(tmp_path, "broken.xml", xml.replace("<worldbody>", "<worldbody><bogus/>"))
    with pytest.raises(ModelError, match="MuJoCo cannot compile it"):
        adapt(broken)

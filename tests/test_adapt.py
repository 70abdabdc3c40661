"""``lbcl-mj adapt``: two published-style arms (position servos with frictionloss and a mocap
target; a gripper on a tendon and an equality constraint with a loose cube) become models whose
truth check passes with zero hand edits, every change printed."""

from __future__ import annotations

import mujoco
import pytest
from conftest import REPO

from lbcl_mj.cli import main
from lbcl_mj.errors import ModelError
from lbcl_mj.plant.adapt import adapt
from lbcl_mj.plant.check import check_random_states
from lbcl_mj.studies.check_truth import check_along_run

PUBLISHED = REPO / "tests" / "data" / "published"


@pytest.mark.parametrize("name", ["servo_arm", "gripper_arm"])
def test_an_adapted_arm_passes_both_rules_with_no_hand_edit(tmp_path, capsys, name):
    out = tmp_path / f"{name}_adapted.xml"
    assert main(["adapt", str(PUBLISHED / f"{name}.xml"), "-o", str(out)]) == 0
    printed = capsys.readouterr().out
    assert "contacts disabled" in printed and "check-truth" in printed
    assert check_random_states(out, n_states=20).relative <= 1e-9
    along, gap = check_along_run(out, duration=1.0)
    assert along.relative <= 1e-9 and gap.relative <= gap.tolerance


def test_the_changes_are_the_ones_a_user_made_by_hand():
    servo = adapt(PUBLISHED / "servo_arm.xml")
    text = "\n".join(servo.changes)
    assert "actuator 'a1' on joint 'j1': a servo → <motor>" in text
    assert "ctrlrange [-20, 20] from the joint's actuatorfrcrange" in text  # not ±2.9 (position)
    assert "frictionloss 0.2 → the smooth Coulomb term" in text
    m = mujoco.MjModel.from_xml_string(servo.xml)
    assert list(m.actuator_ctrlrange[0]) == [-20, 20] and m.actuator_biastype[0] == 0
    assert m.nkey == 0 and m.nsensor == 0 and m.dof_frictionloss.max() == 0
    grip = adapt(PUBLISHED / "gripper_arm.xml")
    text = "\n".join(grip.changes)
    for words in (
        "removed tendon 'split'",
        "removed body 'left_finger'",
        "removed body 'cube'",
        "removed actuator 'grip'",
        "ctrlrange [-25, 25] from the actuator's forcerange",
    ):
        assert words in text, words
    m = mujoco.MjModel.from_xml_string(grip.xml)
    assert m.njnt == 3 and m.ntendon == 0 and m.neq == 0 and m.nu == 3


def test_keep_mass_welds_the_gripper_and_a_missing_limit_is_a_warning(tmp_path):
    kept = adapt(PUBLISHED / "gripper_arm.xml", keep_mass=True)
    m = mujoco.MjModel.from_xml_string(kept.xml)
    assert m.njnt == 3 and m.nbody >= 6  # the fingers are there, without their joints
    assert any("welded body 'left_finger'" in c for c in kept.changes)
    text = (PUBLISHED / "servo_arm.xml").read_text().replace('actuatorfrcrange="-20 20"', "")
    path = tmp_path / "servo_unlimited.xml"
    path.write_text(text)
    bare = adapt(path)
    assert any("--torque-limit" in w for w in bare.warnings)
    limited = adapt(path, torque_limit=15.0)
    assert "ctrlrange [-15, 15] from --torque-limit" in "\n".join(limited.changes)
    with pytest.raises(ModelError, match="no joint named 'nope'"):
        adapt(PUBLISHED / "servo_arm.xml", joints=["nope"])

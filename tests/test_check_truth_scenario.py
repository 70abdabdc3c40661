"""``check-truth --scenario``: the rules checked on the physics a scenario will run — its
integrator and steps — not only on the model's own."""

from __future__ import annotations

from conftest import REPO

from lbcl_mj.cli import main

CIRCULAR = REPO / "scenarios" / "arm" / "circular.toml"
MODEL = REPO / "models" / "scene_arm2dof.xml"


def _scenario(tmp_path, physics_dt: float, damping: float = 1.0):
    """The arm's circle at ``physics_dt``, its joints' damping × ``damping`` (a stiffer arm,
    whose implicit damping a coarse Euler step integrates far from q̈)."""
    model = MODEL
    if damping != 1.0:
        arm = (MODEL.parent / "arm2dof.xml").read_text()
        for d in ("0.02", "0.015"):
            arm = arm.replace(f'damping="{d}"', f'damping="{float(d) * damping:g}"')
        (tmp_path / "arm2dof.xml").write_text(arm)
        model = tmp_path / "scene_arm2dof.xml"
        model.write_text(MODEL.read_text())
    text = CIRCULAR.read_text().replace("physics_dt = 0.001", f"physics_dt = {physics_dt}")
    text = text.replace('model = "../../models/scene_arm2dof.xml"', f'model = "{model}"')
    path = tmp_path / f"circular_{physics_dt}.toml"
    path.write_text(text)
    return path


def test_the_scenarios_own_physics_is_checked(tmp_path, capsys):
    ok = ["check-truth", "--scenario", str(_scenario(tmp_path, 0.001)), "--duration", "2"]
    assert main([*ok, "--states", "20"]) == 0
    out = capsys.readouterr().out
    assert "arm_circular's own run (2 s, its physics)" in out and "FAILED" not in out
    stiff = _scenario(tmp_path, 0.01, damping=20.0)
    coarse = ["check-truth", "--scenario", str(stiff), "--duration", "2"]
    assert main([*coarse, "--states", "20"]) == 4  # Euler at 10 ms: the integration rule fails
    assert "integration rule along the run" in capsys.readouterr().out
    own = ["check-truth", str(tmp_path / "scene_arm2dof.xml"), "--duration", "2"]
    assert main([*own, "--states", "20"]) == 0  # the same model at its own 1 ms step passes


def test_a_model_other_than_the_scenarios_is_refused(tmp_path, capsys):
    other = REPO / "models" / "scene_puma3dof.xml"
    args = ["check-truth", str(other), "--scenario", str(_scenario(tmp_path, 0.001))]
    assert main(args) == 2
    assert "give one" in capsys.readouterr().err

"""The command line's habits: --version, python -m lbcl_mj, --set and --duration on every
command that takes a scenario, defaults and an example in every --help, -q, a model named
where a scenario belongs, progress with an ETA, a total that is the process's wall time."""

from __future__ import annotations

import json
import subprocess
import sys
import time

import pytest

from lbcl_mj.cli import main
from lbcl_mj.cli.args import EXAMPLES, parser
from lbcl_mj.cli.commands import Progress
from lbcl_mj.phases import Phases, process_age


def test_version_and_python_dash_m(capsys):
    with pytest.raises(SystemExit) as exc:
        parser().parse_args(["--version"])
    assert exc.value.code == 0 and capsys.readouterr().out.startswith("lbcl-mj ")
    out = subprocess.run(
        [sys.executable, "-m", "lbcl_mj", "--help"], capture_output=True, text=True, check=True
    )
    assert "robustness-study" in out.stdout and "python -m lbcl_mj" in out.stdout


def test_every_command_has_an_example_and_says_its_defaults():
    sub = next(a for a in parser()._actions if a.dest == "command")
    assert set(sub.choices) == set(EXAMPLES)
    for name, p in sub.choices.items():
        text = " ".join(p.format_help().split())
        assert f"example: {EXAMPLES[name]}" in text, name
        assert "-q, --quiet" in text, name
        for action in p._actions:
            if action.option_strings and action.default not in (None, False, [], "==SUPPRESS=="):
                assert "default" in (p._get_formatter()._get_help_string(action)), (name, action)
    assert "(default: 10)" in sub.choices["robustness-study"].format_help()


def test_set_and_duration_change_the_scenario_as_the_file_would(tmp_path, capsys):
    out = tmp_path / "r"
    sets = ["sim.duration=1.5", "stack.policy=maxmin", "events.disturbance=step"]
    sets += ["events.disturbance_torque=[0.1, 0.2]"]  # a list value, where it acts
    code = main(["run", "arm/circular", *(f"--set={s}" for s in sets), "--out", str(out), "-q"])
    assert code == 0
    data = json.loads((out / "results.json").read_text())
    assert data["steps"] == 150 and data["scenario"]["stack"]["policy"] == "maxmin"
    assert data["scenario"]["changes"]["sim.duration"] == 1.5
    assert "physics:" not in capsys.readouterr().err  # -q: no notes
    assert main(["run", "arm/circular", "--duration", "0.5", "--out", str(tmp_path / "d")]) == 0
    assert json.loads((tmp_path / "d" / "results.json").read_text())["steps"] == 50


@pytest.mark.parametrize(
    ("args", "words"),
    [
        (["--set", "gains.gamma1=-1"], "gains.gamma1"),
        (["--set", "gains.nope=1"], "gains.nope"),
        (["--set", "gains"], "KEY=VALUE"),
        (["--set", "sim.duration=1", "--set", "sim.duration.x=2"], "sim.duration"),
    ],
)
def test_a_bad_set_is_refused_in_one_line_naming_the_key(tmp_path, capsys, args, words):
    assert main(["run", "arm/circular", *args, "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and words in err[0]
    assert not (tmp_path / "o").exists()


def test_a_model_where_a_scenario_belongs_says_so(tmp_path, capsys):
    assert main(["run", "models/scene_arm2dof.xml", "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert "not a scenario" in err and "expected a scenario .toml" in err


def test_progress_has_an_eta_and_names_the_variant(capsys):
    from lbcl_mj.studies.jobs import Job

    p = Progress()
    job = Job("scenarios/arm/circular.toml", "alg1", 3, changes=(("stack.policy", "maxmin"),))
    for i in range(1, 4):
        p(i, 10, job)
        time.sleep(0.01)
    err = capsys.readouterr().err
    assert "[3/10] circular alg1 seed 3, policy=maxmin" in err and "ETA" in err


def test_the_summary_total_is_the_processs_wall_time(monkeypatch):
    """The total counts from the process's start (its start-up and imports included), read
    from /proc: no clock is compared with another (no timed assertion)."""
    from types import SimpleNamespace

    from lbcl_mj import phases

    assert process_age() > 0  # the test process has been running
    assert Phases().started == phases.PROCESS_START
    monkeypatch.setattr(phases, "time", SimpleNamespace(perf_counter=lambda: 112.5))
    ph = Phases(started=100.0)
    ph.durations["runs"] = 9.0
    assert ph.summary() == "time: runs 9.0 s; total 12.5 s"


def test_compare_prints_a_short_summary_and_verbose_the_whole_report(tmp_path, capsys):
    """The main job's console (issue "first contact"): what ran, each law's errors published →
    tuned, where the report is — at most 20 lines in all; ``-v`` prints the full report."""
    args = ["compare", "arm/circular", "--duration", "1", "--no-rrd", "--out", str(tmp_path)]
    assert main(args) == 0
    out, err = capsys.readouterr()
    lines = out.splitlines() + [x for x in err.replace("\r", "\n").splitlines() if x.strip()]
    shown = [x for x in lines if not x.startswith("[")]  # the progress line rewrites itself
    assert len(shown) + 1 <= 20, shown
    assert "| Algorithm 1 | " in out and "→" in out and str(tmp_path / "report.md") in out
    assert "## Each law as published and tuned" not in out
    assert main([*args, "-v"]) == 0
    assert "## Each law as published and tuned" in capsys.readouterr().out

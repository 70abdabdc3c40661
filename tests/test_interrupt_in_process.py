"""Ctrl-C inside a run made in this process — a study's job with one worker, the oracle's
warm starts, a probe — stops the study (KeyboardInterrupt) instead of going on with the
truncated run; the jobs finished before it are kept and a rerun resumes from them."""

from __future__ import annotations

import pytest
from conftest import REPO

from lbcl_mj.plant.mujoco_plant import MujocoPlant
from lbcl_mj.studies.jobs import Execution, Job, run_jobs
from lbcl_mj.studies.oracle import warm_starts

ARM = REPO / "scenarios" / "arm" / "circular.toml"
SHORT = (("sim.duration", 0.5),)


@pytest.fixture
def ctrl_c_at(monkeypatch):
    """Ctrl-C (KeyboardInterrupt, as the terminal's SIGINT raises it) at the ``k``-th control
    step counted over the whole test, inside the loop's own handler."""

    def arm(k: int) -> None:
        count = [0]
        prepare = MujocoPlant.prepare

        def interrupted(self) -> None:
            count[0] += 1
            if count[0] == k:
                raise KeyboardInterrupt
            prepare(self)

        monkeypatch.setattr(MujocoPlant, "prepare", interrupted)

    return arm


def test_the_oracles_warm_starts_stop_on_ctrl_c(ctrl_c_at):
    from lbcl_mj.scenario import load_scenario

    ctrl_c_at(20)  # in the first of the three runs
    with pytest.raises(KeyboardInterrupt):
        warm_starts(load_scenario(ARM, dict(SHORT)))


def test_an_in_process_study_stops_keeps_what_finished_and_resumes(ctrl_c_at, tmp_path):
    jobs = [Job(str(ARM), law, 0, changes=SHORT) for law in ("alg1", "baseline", "alg2")]
    store = tmp_path / "jobs"
    ctrl_c_at(2 * 50 + 10)  # 50 steps a run: the third job, mid-run
    with pytest.raises(KeyboardInterrupt):
        run_jobs(list(jobs), Execution(workers=1, store=store))
    again = Execution(workers=1, store=store)
    results = run_jobs(list(jobs), again)
    assert again.tally == {"found": 2, "ran": 1}  # the two finished ones kept
    assert [r["metrics"]["steps"] for r in results] == [50, 50, 50]  # none of them partial

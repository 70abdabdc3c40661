"""The pool names the job that failed: a job's exception, or a worker that died, is a
``JobError`` naming the job — never a bare BrokenProcessPool, never a pool that waits for ever."""

from __future__ import annotations

import os
import re
import signal
import time
from dataclasses import dataclass

import pytest
from conftest import REPO

from lbcl_mj.cli import main
from lbcl_mj.errors import ConfigError
from lbcl_mj.studies.jobs import run_jobs
from lbcl_mj.studies.pool import JobError, in_background


@dataclass(frozen=True)
class Task:
    value: int
    action: str = "ok"  # "ok", "raise", "die"

    def describe(self) -> str:
        return f"task {self.value}"


def work(task: Task) -> int:
    if task.action == "raise":
        raise ConfigError(f"bad value {task.value}")
    if task.action == "die":
        os.kill(os.getpid(), signal.SIGKILL)  # as the system's OOM killer would
    time.sleep(0.05)
    return task.value * 10


def failing_run_job(job):
    raise ConfigError("the model went away")


@pytest.mark.parametrize("workers", [1, 2])
def test_results_come_back_in_job_order(workers):
    assert run_jobs([Task(i) for i in range(5)], workers, fn=work) == [0, 10, 20, 30, 40]


def follow_ups(i: int, result: int) -> list[Task]:
    """Task 1 allows two more; each of those (values 100, 101) allows one (1000, 1010)."""
    if result == 10:
        return [Task(100), Task(101)]
    return [Task(result)] if result in (1000, 1010) else []


@pytest.mark.parametrize("workers", [1, 2])
def test_follow_ups_run_as_their_results_allow_and_come_back_in_index_order(workers):
    """``then``: the jobs a result allows are appended and run; the results list follows the
    grown job list; the progress total grows with it."""
    jobs, seen = [Task(0), Task(1), Task(2)], []
    out = run_jobs(jobs, workers, lambda d, n, j: seen.append((d, n)), follow_ups, fn=work)
    assert [j.value for j in jobs] == [0, 1, 2, 100, 101, 1000, 1010]
    assert out == [0, 10, 20, 1000, 1010, 10000, 10100]
    assert [d for d, _ in seen] == list(range(1, 8)) and seen[-1] == (7, 7)
    assert all(n >= 3 for _, n in seen)


@pytest.mark.parametrize("workers", [1, 2])
def test_background_jobs_run_once_each_while_the_caller_works(workers, tmp_path):
    jobs, calls = [Task(i) for i in range(5)], []

    def counted(task: Task) -> int:  # in this process (one worker) the calls can be counted
        calls.append(task.value)
        return work(task)

    with in_background(work if workers > 1 else counted, jobs, workers) as results:
        busy = sum(range(10_000))  # the caller's own work meanwhile
        assert results() == [0, 10, 20, 30, 40] and busy == 49_995_000
        assert results() == [0, 10, 20, 30, 40]  # asked again: the same, nothing run again
    assert calls == ([] if workers > 1 else [0, 1, 2, 3, 4])


@pytest.mark.parametrize("workers", [1, 2])
def test_a_background_job_that_raises_is_reported_as_that_jobs_error(workers):
    jobs = [Task(0), Task(1, "raise"), Task(2)]
    with pytest.raises(JobError) as info, in_background(work, jobs, workers) as results:
        results()
    assert info.value.jobs == (jobs[1],) and isinstance(info.value.cause, ConfigError)


@pytest.mark.parametrize("workers", [1, 2])
def test_a_job_that_raises_is_reported_as_that_jobs_error(workers):
    jobs = [Task(0), Task(1), Task(2, "raise"), Task(3)]
    with pytest.raises(JobError) as info:
        run_jobs(jobs, workers, fn=work)
    assert info.value.jobs == (jobs[2],) and isinstance(info.value.cause, ConfigError)
    assert str(info.value) == "task 2: ConfigError: bad value 2"


def test_a_worker_that_dies_is_reported_naming_the_jobs_it_may_have_run():
    jobs = [Task(0), Task(1, "die"), Task(2), Task(3)]
    t0 = time.perf_counter()
    with pytest.raises(JobError) as info:
        run_jobs(jobs, 2, fn=work)
    assert time.perf_counter() - t0 < 30  # reported, not waited for
    assert info.value.cause is None and jobs[1] in info.value.jobs
    assert "worker process died" in str(info.value) and "task 1" in str(info.value)


def test_cli_reports_a_failing_run_as_that_run_in_one_line(tmp_path, capsys, monkeypatch):
    """A run that fails inside a pool worker: one line naming law, seed and scenario, exit 2."""
    import lbcl_mj.studies.compare as comparison
    import lbcl_mj.studies.jobs as study

    monkeypatch.setattr(study, "run_job", failing_run_job)
    monkeypatch.setattr(comparison, "run_job", failing_run_job)  # its pool's runs
    monkeypatch.setattr(study, "warm_up", lambda sc: 0.0)
    scenario = REPO / "scenarios" / "paper" / "f1_circular.toml"
    code = main(["compare", str(scenario), "--out", str(tmp_path / "c"), "--workers", "2"])
    err = capsys.readouterr().err.strip().splitlines()[-1]
    assert code == 2
    laws = "alg1|alg2|baseline|rbf_cl|regressor_cl"
    assert re.match(rf"lbcl-mj: error: ({laws}) seed 0 of ", err)  # the first to fail
    assert "f1_circular.toml" in err
    assert err.endswith("ConfigError: the model went away") and "Traceback" not in err

"""Workers never compile: before a pool forks, the parent loads the compiled code of every
variant its jobs will run — a ``--set stack.policy=maxmin`` variant too, whose refresh is
compiled apart (reliability class 7: the parent warmed up the plain step only)."""

from __future__ import annotations

from conftest import ARM

from lbcl_mj.studies import jobs as jobs_module
from lbcl_mj.studies.jobs import Job, run_jobs


def _law(job: Job) -> str:  # a job that runs nothing: only the warm-up is under test
    return job.law


def test_the_parent_warms_up_every_stack_policy_its_jobs_use(monkeypatch):
    warmed = []
    monkeypatch.setattr(jobs_module, "warm_up", lambda sc: warmed.append(sc.stack.policy))
    scenario = str(ARM / "circular.toml")
    todo = [
        Job(scenario, "alg1", 0),
        Job(scenario, "alg1", 1),
        Job(scenario, "alg1", 0, changes=(("stack.policy", "maxmin"),)),
        Job(scenario, "baseline", 0, changes=(("stack.policy", "maxmin"),)),
    ]
    assert run_jobs(todo, workers=2, fn=_law) == ["alg1", "alg1", "alg1", "baseline"]
    assert sorted(set(warmed)) == ["maxmin", "window"] and len(warmed) == 2  # once per variant

"""Every study runs on the same job machinery (studies/jobs.run_jobs): finished jobs are kept
in the store and a rerun resumes from them with the same numbers; a job interrupted or a file
truncated is run again; follow-ups are planned from stored results too; a stored run is never
reused for a changed scenario; a study on a local Dask cluster gives the pool's numbers."""

from __future__ import annotations

import json
import re

import numpy as np
import pytest
from conftest import ARM

from lbcl_mj.cli import main
from lbcl_mj.studies.jobs import Execution, Job, run_job, run_jobs
from lbcl_mj.studies.store import Store

CHANGES = (("sim.duration", 0.5),)


def jobs() -> list[Job]:
    return [Job(str(ARM / "circular.toml"), law, 0, changes=CHANGES) for law in ("alg1", "rbf_cl")]


def same(a: dict, b: dict) -> bool:
    """Two results of one job alike in every number but the clocks."""
    clocks = re.compile(r"wall|_s$|compile|clock|step_compiled")
    keep = [k for k in a["metrics"] if not clocks.search(k)]
    return np.array_equal(a["theta_final"], b["theta_final"]) and all(
        a["metrics"][k] == b["metrics"][k] or a["metrics"][k] != a["metrics"][k] for k in keep
    )


def never(job):
    raise AssertionError(f"{job} ran again")


def seed_plus_ten(i: int, result: dict) -> list[Job]:
    """Each first-round result allows one follow-up: the same law at seed 10."""
    job = result["job"]
    return [Job(job.scenario, job.law, 10, changes=CHANGES)] if job.seed == 0 else []


def interrupt_second(job):
    if job.law == "rbf_cl":
        raise KeyboardInterrupt
    return run_job(job)


def test_a_rerun_resumes_from_the_store_with_the_same_numbers(tmp_path):
    ex = Execution(workers=1, store=tmp_path / "jobs")
    first = run_jobs(jobs(), ex, then=seed_plus_ten)
    assert ex.tally == {"found": 0, "ran": 4} and len(list((tmp_path / "jobs").iterdir())) == 4
    again = Execution(workers=1, store=tmp_path / "jobs")
    planned = jobs()
    second = run_jobs(planned, again, then=seed_plus_ten, fn=never)  # follow-ups from the store
    assert again.tally == {"found": 4, "ran": 0} and [j.seed for j in planned] == [0, 0, 10, 10]
    assert all(same(a, b) for a, b in zip(first, second, strict=True))


def test_an_interrupted_study_keeps_what_finished_and_a_truncated_file_is_rerun(tmp_path):
    store = tmp_path / "jobs"
    with pytest.raises(KeyboardInterrupt):
        run_jobs(jobs(), Execution(workers=1, store=store), fn=interrupt_second)
    assert len(list(store.iterdir())) == 1  # alg1 finished and kept; rbf_cl never stored
    ex = Execution(workers=1, store=store)
    run_jobs(jobs(), ex)
    assert ex.tally == {"found": 1, "ran": 1}
    path = Store(store).path(jobs()[0])
    path.write_bytes(path.read_bytes()[:100])  # a crash mid-write of an older version
    ex = Execution(workers=1, store=store)
    run_jobs(jobs(), ex)
    assert ex.tally == {"found": 1, "ran": 1}


def test_a_stored_run_is_not_reused_for_a_changed_scenario(tmp_path):
    from lbcl_mj.studies import store

    model = (ARM / "../../models/scene_arm2dof.xml").resolve()
    text = (ARM / "circular.toml").read_text().replace("../../models/scene_arm2dof.xml", str(model))
    path = tmp_path / "mine.toml"
    path.write_text(text)
    job = Job(str(path), "alg1", 0, changes=CHANGES)
    before = Store(tmp_path).key(job)
    path.write_text(text + "\n[gains]\nk1 = 31.0\n")
    store._scenario_fingerprint.cache_clear()
    assert Store(tmp_path).key(job) != before


def test_a_study_on_a_local_dask_cluster_gives_the_pools_numbers(tmp_path):
    pool = run_jobs(jobs(), Execution(workers=2), then=seed_plus_ten)
    dask = run_jobs(jobs(), Execution(workers=2, dask="local"), then=seed_plus_ten)
    by_job = {r["job"]: r for r in pool}  # follow-ups are appended in the order results arrive
    assert len(by_job) == len(dask) == 4
    assert all(same(by_job[r["job"]], r) for r in dask)


def test_compare_resumes_from_its_folder_and_says_so(tmp_path, capsys):
    args = ["compare", "arm/circular", "--duration", "1", "-q", "--no-rrd"]
    out = tmp_path / "c"
    assert main([*args, "--out", str(out)]) == 0
    first = json.loads((out / "results.json").read_text())
    capsys.readouterr()
    assert main([*args, "--out", str(out)]) == 0
    said = capsys.readouterr().out
    assert re.search(r"resumed: \d+ runs found finished in .*, 0 run now", said)
    second = json.loads((out / "results.json").read_text())
    for run in (first, second):  # the clocks, and whether θ* was fitted now or read back
        run.pop("phases_s"), run["oracle"].pop("cached"), run["oracle"]["trajectory"].pop("cached")
    assert json.dumps(first, sort_keys=True) == json.dumps(second, sort_keys=True)


def test_the_store_keys_on_the_code_that_makes_results_not_on_reports():
    """An edit of a report, the CLI or a study's tables keeps every stored run; the code a run
    imports — everything studies/jobs.py and studies/oracle.py reach but the executors and the
    store — is in the key (a run module that imported a reader would be missed: this fails)."""
    from lbcl_mj._jit import PACKAGE_DIR, _imports, _module_name
    from lbcl_mj.studies.store import makes_results

    texts = {}
    for path in PACKAGE_DIR.rglob("*.py"):
        rel = path.relative_to(PACKAGE_DIR)
        texts[_module_name(rel)] = (rel, path.read_text(encoding="utf-8"))
    graph = {n: _imports(n, rel, text, texts.keys()) for n, (rel, text) in texts.items()}

    def reach(root: str) -> set[str]:
        """What ``root`` imports, transitively — not through the packages' __init__ files
        (lbcl_mj's imports the API only on first attribute access)."""
        seen, todo = set(), [root]
        while todo:
            name = todo.pop()
            if name not in seen and texts[name][0].name != "__init__.py":
                seen.add(name)
                todo += graph[name]
        return {texts[n][0].as_posix() for n in seen}

    assert not makes_results("report/compare.py") and not makes_results("cli/commands.py")
    assert not makes_results("studies/stats.py") and makes_results("sim/loop.py")
    assert makes_results("studies/compare.py", runner="studies/compare.py")
    executors = {"studies/pool.py", "studies/store.py", "studies/cluster.py"}
    for root in ("lbcl_mj.studies.jobs", "lbcl_mj.studies.oracle"):
        missed = sorted(r for r in reach(root) - executors if not makes_results(r))
        assert not missed, f"{root} imports {missed}, which the store's key leaves out"

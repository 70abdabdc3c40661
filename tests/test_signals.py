"""Signals: SIGTERM stops a pooled sweep like Ctrl-C (exit 143, every finished run kept), and
neither SIGTERM nor kill -9 of the command leaves a worker running; a huge sweep queues at once."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

from lbcl_mj.studies.pool import IN_FLIGHT, imap_unordered

MODEL = (Path(__file__).resolve().parents[1] / "models" / "paper_plant.xml").as_posix()


def long_sweep(tmp_path: Path) -> subprocess.Popen:
    sc = tmp_path / "long.toml"
    sc.write_text(f'name = "long"\n[sim]\nduration = 100.0\n[plant]\nmodel = "{MODEL}"\n')
    cmd = [sys.executable, "-m", "lbcl_mj", "sweep", str(sc), "--laws", "alg1,baseline"]
    cmd += ["--seeds", "0:20", "--workers", "2", "--out", str(tmp_path / "out"), "-q"]
    return subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)


def children(pid: int) -> set[int]:
    out = set()
    for task in Path(f"/proc/{pid}/task").glob("*"):
        text = (task / "children").read_text() if (task / "children").exists() else ""
        out |= {int(x) for x in text.split()}
    return out


def alive(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return False
    return state != "Z"


def workers_of(proc: subprocess.Popen, tmp_path: Path) -> set[int]:
    deadline = time.time() + 120
    while time.time() < deadline:
        done = list((tmp_path / "out").glob("runs/*/*/*/seed*.json"))
        kids = children(proc.pid)
        if done and len(kids) >= 2:
            return kids
        time.sleep(0.05)
    raise AssertionError("the sweep never started its workers")


def test_sigterm_stops_a_sweep_like_ctrl_c_and_leaves_no_worker(tmp_path):
    proc = long_sweep(tmp_path)
    kids = workers_of(proc, tmp_path)
    proc.send_signal(signal.SIGTERM)
    code, err = proc.wait(timeout=30), proc.stderr.read()
    assert code == 143 and "rerun the same command to resume" in err, (code, err)
    time.sleep(1.0)
    assert not any(alive(k) for k in kids)


def test_kill_9_of_the_command_takes_its_workers_with_it(tmp_path):
    proc = long_sweep(tmp_path)
    kids = workers_of(proc, tmp_path)
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait(timeout=30)
    deadline = time.time() + 10
    while time.time() < deadline and any(alive(k) for k in kids):
        time.sleep(0.1)
    assert not any(alive(k) for k in kids)


def _slow(x: int) -> int:
    time.sleep(0.01)
    return x


def test_jobs_are_submitted_lazily_so_a_huge_queue_costs_nothing():
    jobs = range(300_000)
    t0 = time.perf_counter()
    results = imap_unordered(_slow, jobs, 2)
    first = next(results)
    assert time.perf_counter() - t0 < 5  # not 300 000 futures first
    assert first[1] in range(2 * IN_FLIGHT)
    results.close()  # stops the pool


def test_an_unreachable_or_silent_scheduler_stops_in_one_line_with_no_folder(tmp_path, capsys):
    import socket
    import threading

    from lbcl_mj.cli import main
    from lbcl_mj.studies import cluster

    sc = tmp_path / "s.toml"
    sc.write_text(f'name = "s"\n[sim]\nduration = 1.0\n[plant]\nmodel = "{MODEL}"\n')
    free = socket.socket()
    free.bind(("127.0.0.1", 0))
    port = free.getsockname()[1]
    free.close()  # nothing listens there now
    args = ["sweep", str(sc), "--seeds", "1", "--out", str(tmp_path / "o")]
    for command in (args, ["compare", str(sc), "--out", str(tmp_path / "o")]):  # and a study
        assert main([*command, "--dask", f"tcp://127.0.0.1:{port}"]) == 2
        assert "cannot reach the scheduler" in capsys.readouterr().err
        assert not (tmp_path / "o").exists()
    silent = socket.socket()  # accepts the connection, never answers
    silent.bind(("127.0.0.1", 0))
    silent.listen(5)
    accepted = []
    threading.Thread(target=lambda: accepted.append(silent.accept()), daemon=True).start()
    old, cluster.DASK_DEADLINE = cluster.DASK_DEADLINE, 3.0
    try:
        t0 = time.perf_counter()
        address = f"tcp://127.0.0.1:{silent.getsockname()[1]}"
        assert main([*args, "--dask", address]) == 2
        assert time.perf_counter() - t0 < 20
    finally:
        cluster.DASK_DEADLINE = old
        silent.close()
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and ("no answer within" in err[0] or "cannot reach" in err[0])
    assert not (tmp_path / "o").exists()

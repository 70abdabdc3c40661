"""A truncated entry of numba's cache is compiled again with a one-line note, never a crash."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest
from conftest import REPO

SCRIPT = """
import sys
sys.path.insert(0, {folder!r})
from lbcl_mj._jit import specialized
import mod_nb
print(specialized(mod_nb.add, 1.0, 2.0)(1.0, 2.0))
"""


def test_a_truncated_cache_entry_is_recompiled_with_a_note(tmp_path):
    (tmp_path / "mod_nb.py").write_text(
        "import numba\n\n@numba.njit(cache=True)\ndef add(x, y):\n    return x + y\n"
    )
    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path / "cache"), "PYTHONPATH": str(REPO)}
    cmd = [sys.executable, "-c", SCRIPT.format(folder=str(tmp_path))]
    first = subprocess.run(cmd, capture_output=True, text=True, env=env, check=True)
    assert first.stdout.strip() == "3.0"
    entries = list((tmp_path / "cache").rglob("*.nbc"))
    assert entries
    for entry in entries:
        entry.write_bytes(entry.read_bytes()[:20])  # truncated
    again = subprocess.run(cmd, capture_output=True, text=True, env=env)
    assert again.returncode == 0 and again.stdout.strip() == "3.0", again.stderr[-500:]
    assert "does not load (UnpicklingError): compiling it again" in again.stderr
    assert "Traceback" not in again.stderr


CALLBACK = """
from lbcl_mj.plant import native_force
native_force._install()  # compiles the passive-force cfunc, or loads it from the cache
print("installed")
"""


def test_a_truncated_passive_force_callback_is_compiled_again_with_a_note(tmp_path):
    """A cfunc too — MuJoCo's passive-force callback, the one compiled function numba loads
    outside a dispatcher. Every file of its cache truncated: a note, a fresh compile, no
    traceback; the next process loads the new entry without a note."""
    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path / "cache"), "PYTHONPATH": str(REPO)}
    cmd = [sys.executable, "-c", CALLBACK]
    first = subprocess.run(cmd, capture_output=True, text=True, env=env, check=True)
    assert first.stdout.strip() == "installed"
    files = [p for p in (tmp_path / "cache").rglob("*") if p.is_file()]
    assert any("passive" in p.name for p in files)
    for path in files:
        path.write_bytes(path.read_bytes()[:20])  # every file truncated
    again = subprocess.run(cmd, capture_output=True, text=True, env=env)
    assert again.returncode == 0 and again.stdout.strip() == "installed", again.stderr[-800:]
    assert "for _build_callback.<locals>.passive does not load (UnpicklingError)" in again.stderr
    assert "Traceback" not in again.stderr
    third = subprocess.run(cmd, capture_output=True, text=True, env=env, check=True)
    assert "does not load" not in third.stderr


@pytest.mark.slow
def test_a_cache_whose_every_file_is_truncated_recompiles_everything_with_notes(tmp_path):
    """The whole compiled cache of this checkout, every file truncated: a run and a
    comparison still end with exit 0, each damaged function said once, no traceback (the
    compile takes its ≈ 100 s again)."""
    import shutil

    from lbcl_mj._jit import source_hash
    from lbcl_mj.runs import warm_up
    from lbcl_mj.scenario import load_scenario

    warm_up(load_scenario("arm/circular"))  # the cache complete here (`make` compiled it)
    here = Path(os.environ["NUMBA_CACHE_DIR"])
    assert here.name == f"src-{source_hash()}" and here.is_dir()
    base = tmp_path / "cache"
    shutil.copytree(here, base / here.name)
    for path in [p for p in base.rglob("*") if p.is_file()]:
        path.write_bytes(path.read_bytes()[:20])
    env = {**os.environ, "NUMBA_CACHE_DIR": str(base), "PYTHONPATH": str(REPO)}
    lbcl = [sys.executable, "-m", "lbcl_mj"]
    out = tmp_path / "out"
    for args in (
        ["run", "paper/f1_circular", "--duration", "0.5", "--out", str(out / "run")],
        ["compare", "arm/circular", "--duration", "2", "--laws", "alg1", "--workers", "1",
         "--out", str(out / "cmp"), "-q"],
    ):  # fmt: skip
        done = subprocess.run(lbcl + args, capture_output=True, text=True, env=env, cwd=tmp_path)
        assert done.returncode == 0 and "Traceback" not in done.stderr, done.stderr[-1500:]
        notes = [line for line in done.stderr.splitlines() if "does not load" in line]
        assert len(notes) == len(set(notes))  # each function once
    assert (out / "cmp" / "report.md").is_file()

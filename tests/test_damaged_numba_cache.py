"""A truncated entry of numba's cache is compiled again with a one-line note, never a crash."""

from __future__ import annotations

import os
import subprocess
import sys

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

"""The numba cache folder: beside the sources, or per user when the package is read-only —
and keyed by the hash of the compiled code's sources, so no edit ever runs a stale compile and
an edit elsewhere compiles nothing."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys

from lbcl_mj._jit import PACKAGE_DIR, cache_dir, compiled_modules, source_hash


def test_cache_stays_beside_a_writable_package():
    assert cache_dir(True, {"HOME": "/home/u"}, "abc") == str(
        PACKAGE_DIR / "__pycache__" / "numba" / "src-abc"
    )


def test_read_only_package_caches_per_user_unless_the_user_chose():
    assert cache_dir(False, {"HOME": "/home/u"}, "abc") == "/home/u/.cache/lbcl_mj/numba/src-abc"
    assert cache_dir(False, {"HOME": "/h", "XDG_CACHE_HOME": "/x"}, "1") == "/x/lbcl_mj/numba/src-1"
    assert cache_dir(False, {"NUMBA_CACHE_DIR": "/mine"}, "1") == "/mine/src-1"
    assert cache_dir(True, {"NUMBA_CACHE_DIR": "/mine/src-1"}, "1") == "/mine/src-1"  # a child


def _copy(tmp_path):
    pkg = tmp_path / "lbcl_mj"
    shutil.copytree(PACKAGE_DIR, pkg, ignore=shutil.ignore_patterns("__pycache__", "_shipped"))
    return pkg


def _edit_docstring(path):
    text = path.read_text()
    assert text.startswith('"""')
    path.write_text('"""An edited docstring. ' + text[3:])


def test_editing_compiled_code_or_what_it_imports_changes_the_cache_folder(tmp_path):
    """numba keys a cache on the decorated function's own file; the control step inlines
    helpers from other modules, so the folder must change when any of them changes — and
    when a module they import their constants from changes (stack/layout.py, laws/family.py)."""
    pkg = _copy(tmp_path)
    before = source_hash(pkg)
    assert before == source_hash(PACKAGE_DIR)
    for rel in ("stack/maxmin.py", "stack/layout.py", "laws/family.py", "sim/step.py"):
        helper = pkg / rel
        original = helper.read_text()
        helper.write_text(original + "\n# an edit\n")
        assert source_hash(pkg) != before, rel
        helper.write_text(original)
    assert source_hash(pkg) == before


def test_the_compiled_code_is_what_its_decorators_and_imports_say():
    names = set(compiled_modules())
    assert {"lbcl_mj.sim.step", "lbcl_mj.network.kernel", "lbcl_mj.stack.layout"} <= names
    assert {"lbcl_mj.laws.family", "lbcl_mj.errors"} <= names  # imported by compiled modules
    for outside in ("report", "studies", "cli", "scenario"):
        assert not any(n.startswith(f"lbcl_mj.{outside}") for n in names), outside


def test_editing_a_report_docstring_compiles_nothing(tmp_path):
    """A docstring of report/compare.py edited in a copy of the package: the same cache
    folder, and a process that imports the edited copy loads the compiled code it already
    had — numba's own record (the dispatcher's cache hits), not a time."""
    pkg = _copy(tmp_path)
    before = source_hash(pkg)
    _edit_docstring(pkg / "report" / "compare.py")
    _edit_docstring(pkg / "studies" / "compare.py")
    assert source_hash(pkg) == before
    code = (
        "import sys\n"
        f"sys.path.insert(0, {str(tmp_path)!r})\n"
        "import numpy as np\n"
        "import lbcl_mj.report.compare\n"
        "from lbcl_mj.sim.step import divergence_code as d\n"
        "assert lbcl_mj.report.compare.__doc__.startswith('An edited')\n"
        "d(np.zeros(4), np.zeros(3), 1.0, np.zeros(2, np.int64), np.zeros(1, np.int64))\n"
        "print(sum(d.stats.cache_hits.values()), sum(d.stats.cache_misses.values()))\n"
    )
    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path / "cache")}
    env.pop("LBCL_MJ_NO_JIT", None)
    run = lambda: subprocess.run(  # noqa: E731
        [sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True
    ).stdout.split()
    assert run() == ["0", "1"]  # compiled once, in the copy
    _edit_docstring(pkg / "report" / "compare.py")  # and edited again
    assert run() == ["1", "0"]  # loaded from the cache


def test_numba_caches_in_the_folder_chosen_before_it_is_imported():
    """Whatever ``lbcl_mj`` module a process imports first, numba reads NUMBA_CACHE_DIR after
    ``_jit`` has chosen it (a module importing numba before ``_jit`` would cache beside the
    sources, where an edit of another module does not invalidate the compiled step)."""
    code = (
        "import os, lbcl_mj, numba\n"
        "from lbcl_mj.sim import step\n"
        "from lbcl_mj.network import kernel\n"
        "print(numba.config.CACHE_DIR == os.environ['NUMBA_CACHE_DIR'])\n"
        "print(step.control_step._cache._cache_path.startswith(numba.config.CACHE_DIR))\n"
        "print(kernel._exp_split._cache._cache_path.startswith(numba.config.CACHE_DIR))\n"
    )
    env = {k: v for k, v in os.environ.items() if k != "NUMBA_CACHE_DIR"}
    out = subprocess.run(
        [sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True
    )
    assert out.stdout.split() == ["True", "True", "True"]


BUNDLE_MODULE = """
from typing import NamedTuple
import numpy as np
from lbcl_mj._jit import bundle, entry

class Args(NamedTuple):
    gain: float
    x: np.ndarray
    pair: tuple

@entry
def step(k, a):
    a.x[k] += a.gain * a.pair[1][0]
    return a.x.shape[0]
"""


def test_a_bundle_is_the_same_arrays_and_its_callers_load_from_the_cache(tmp_path):
    """``_jit.bundle``: compiled code writes the NamedTuple's own arrays through it, and a
    function taking one is cached like any other — a second process compiles nothing."""
    (tmp_path / "bundled_mod.py").write_text(BUNDLE_MODULE)
    code = (
        "import sys, numpy as np\n"
        f"sys.path.insert(0, {str(tmp_path)!r})\n"
        "import bundled_mod as b\n"
        "from lbcl_mj._jit import bundle\n"
        "x, y = np.zeros(3), np.array([2.0])\n"
        "a = bundle(b.Args(0.5, x, (np.zeros(1), y)))\n"
        "print(b.step(1, a), b.step(2, a), x.tolist())\n"
        "y[0] = 4.0\n"
        "b.step(0, a)\n"
        "print(x.tolist(), sum(b.step.stats.cache_hits.values()),"
        " sum(b.step.stats.cache_misses.values()))\n"
    )
    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path / "cache")}
    env.pop("LBCL_MJ_NO_JIT", None)
    outs = [
        subprocess.run(
            [sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True
        ).stdout.splitlines()
        for _ in range(2)
    ]
    for out in outs:
        assert out[0] == "3 3 [0.0, 1.0, 1.0]"  # written where Python holds x
        assert out[1].split(maxsplit=3)[:3] == ["[2.0,", "1.0,", "1.0]"]  # y read live
    assert outs[0][1].split()[-2:] == ["0", "1"]  # compiled in the first process
    assert outs[1][1].split()[-2:] == ["1", "0"]  # loaded from the cache in the second

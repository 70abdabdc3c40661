"""The numba cache folder: beside the sources, or per user when the package is read-only."""

from __future__ import annotations

from lbcl_mj._jit import cache_dir


def test_cache_stays_beside_a_writable_package():
    assert cache_dir(True, {"HOME": "/home/u"}) is None


def test_read_only_package_caches_per_user_unless_the_user_chose():
    assert cache_dir(False, {"HOME": "/home/u"}) == "/home/u/.cache/lbcl_mj/numba"
    assert cache_dir(False, {"HOME": "/h", "XDG_CACHE_HOME": "/x"}) == "/x/lbcl_mj/numba"
    assert cache_dir(False, {"NUMBA_CACHE_DIR": "/mine"}) is None

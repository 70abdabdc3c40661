"""Optional numba compilation of the pure per-step math: one source, two runtimes.

Functions decorated with :func:`jit` are written in the subset of numpy that numba compiles.
With numba installed they are compiled (and cached on disk); with ``LBCL_MJ_NO_JIT=1`` in the
environment, or without numba, they run as plain Python on numpy — the reference path the
compiled one is tested against (``tests/test_engine.py``).
"""

from __future__ import annotations

import os

try:
    import numba
except ImportError:  # pragma: no cover - exercised only where numba is absent
    numba = None

ENABLED = numba is not None and os.environ.get("LBCL_MJ_NO_JIT", "") != "1"

if ENABLED:
    # numba's linear algebra calls scipy's BLAS/LAPACK; load it now so that the simulation's
    # threadpool_limits (one BLAS thread: the matrices are tiny) covers it too.
    import scipy.linalg.cython_blas
    import scipy.linalg.cython_lapack  # noqa: F401


def jit(fn=None, **options):
    """``numba.njit(cache=True)`` when :data:`ENABLED`, else the function unchanged."""

    def wrap(f):
        return numba.njit(cache=True, **options)(f) if ENABLED else f

    return wrap(fn) if fn is not None else wrap

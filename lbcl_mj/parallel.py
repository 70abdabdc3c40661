"""Jobs on a process pool that stops at once on Ctrl-C.

The terminal sends SIGINT to the whole process group; the pool's workers ignore it, and the
parent, on KeyboardInterrupt, terminates the pool — runs in progress are dropped (they are
unfinished), every result already yielded is the caller's — and re-raises. Results arrive as
they finish, with their job's index. With one worker (or one job) everything runs in this
process, where a Ctrl-C interrupts the run itself.
"""

from __future__ import annotations

import multiprocessing
import signal
from collections.abc import Callable, Iterator, Sequence
from typing import Any


def _ignore_sigint() -> None:
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def _call(task: tuple[Callable, int, Any]) -> tuple[int, Any]:
    fn, i, job = task
    return i, fn(job)


def imap_unordered(fn: Callable, jobs: Sequence, workers: int) -> Iterator[tuple[int, Any]]:
    """(index, fn(job)) for every job, in the order they finish; ``fn`` must be picklable."""
    if workers <= 1 or len(jobs) <= 1:
        for i, job in enumerate(jobs):
            yield i, fn(job)
        return
    pool = multiprocessing.get_context("fork").Pool(workers, initializer=_ignore_sigint)
    try:
        yield from pool.imap_unordered(_call, [(fn, i, job) for i, job in enumerate(jobs)])
        pool.close()
    except BaseException:  # Ctrl-C, a worker's error, or the caller stopped iterating
        pool.terminate()
        raise
    finally:
        pool.join()


def map_ordered(fn: Callable, jobs: Sequence, workers: int, progress=None) -> list:
    """fn(job) for every job, in job order; ``progress(done, total, job)`` as each finishes."""
    out: list = [None] * len(jobs)
    for done, (i, res) in enumerate(imap_unordered(fn, jobs, workers), start=1):
        out[i] = res
        if progress:
            progress(done, len(jobs), jobs[i])
    return out

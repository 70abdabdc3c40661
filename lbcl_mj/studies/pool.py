"""Jobs on a process pool that stops at once on Ctrl-C and names the job that failed.

The terminal sends SIGINT to the whole process group; the pool's workers ignore it, and the
parent, on KeyboardInterrupt (also raised for SIGTERM and SIGHUP, ``lbcl_mj/cli``), terminates
the workers; every worker also dies with its parent (Linux's parent-death signal), so even a
``kill -9`` of the command leaves none running. Jobs are submitted lazily, a few per worker in
flight, so queueing a huge sweep takes no time and Ctrl-C is honoured at once — runs in
progress are dropped (they are unfinished), every result already yielded is the caller's —
and re-raises. Results arrive as
they finish, with their job's index. With one worker (or one job) everything runs in this
process, where a Ctrl-C interrupts the run itself.

A job that raises is reported as that job's error: :class:`JobError` carries the job and the
original exception (whose type and message survive the trip from the worker). A worker that
dies without raising (killed by the system, a crash inside native code) is a
:class:`JobError` too, naming the jobs that were running — never a bare ``BrokenProcessPool``
or a pool that waits for ever.
"""

from __future__ import annotations

import ctypes
import multiprocessing
import os
import signal
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from contextlib import contextmanager
from typing import Any

from lbcl_mj.errors import LbclError


class JobError(LbclError):
    """A job raised (``cause`` is its exception) or its worker died (``cause`` is None)."""

    def __init__(self, jobs: Sequence[Any], cause: BaseException | None) -> None:
        self.jobs, self.cause = tuple(jobs), cause
        what = ", ".join(map(describe, jobs))
        if cause is None:
            text = (
                f"a worker process died (killed by the system or crashed in native code) "
                f"while running one of: {what}; rerun with --workers 1 to see the "
                "error"
            )
        else:
            text = f"{what}: {type(cause).__name__}: {cause}"
        super().__init__(text)


def describe(job: Any) -> str:
    """A job in words: its ``describe()`` if it has one, else its repr."""
    return job.describe() if hasattr(job, "describe") else repr(job)


PR_SET_PDEATHSIG = 1  # Linux prctl: the signal a process gets when its parent dies
IN_FLIGHT = 2  # jobs queued per worker: submitted lazily, so queueing is never the work
Then = Callable[[int, Any], Sequence[Any]]  # (index, result) → the follow-up jobs it allows


def _worker_init() -> None:
    """In every worker: ignore SIGINT and SIGTERM (the parent stops the pool), restore the
    default SIGHUP, and die with the parent — a ``kill -9`` of the command leaves no worker."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    try:
        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(PR_SET_PDEATHSIG, int(signal.SIGKILL), 0, 0, 0)
    except (OSError, AttributeError):  # not Linux: the parent's own handlers still stop it
        pass
    if os.getppid() == 1:  # the parent died before prctl took effect
        os._exit(1)


def _call(fn: Callable, job: Any) -> Any:
    return fn(job)


def _terminate(pool: ProcessPoolExecutor) -> None:
    """Stop every worker now (the executor's own shutdown would wait for running jobs)."""
    for proc in list((getattr(pool, "_processes", None) or {}).values()):
        proc.terminate()
    pool.shutdown(wait=True, cancel_futures=True)


def _fork_pool(workers: int) -> ProcessPoolExecutor:
    """A pool of ``workers`` forked processes (:func:`_worker_init` in each)."""
    ctx = multiprocessing.get_context("fork")
    return ProcessPoolExecutor(workers, mp_context=ctx, initializer=_worker_init)


def _outcome(fut: Future, job: Any, if_died: Callable[[], Sequence[Any]]) -> Any:
    """A finished future's result; its job's exception, or its worker's death (naming the
    jobs ``if_died()`` gives), as :class:`JobError`."""
    try:
        return fut.result()
    except BrokenProcessPool:
        raise JobError(if_died(), None) from None
    except Exception as exc:
        raise JobError([job], exc) from exc


def _in_flight(jobs: Sequence, pending: dict[Future, int], i: int, workers: int) -> list:
    """The jobs a dead worker may have been running: the first unfinished ones in submission
    order, as many as the pool had handed out (one per worker, and one queued)."""
    unfinished = sorted([i, *pending.values()])
    return [jobs[j] for j in unfinished[: workers + 1]]


def _pooled(
    fn: Callable, jobs: list, workers: int, then: Then | None, meanwhile: Callable | None
) -> Iterator[tuple[int, Any]]:
    workers = min(workers, len(jobs)) if then is None else workers
    pool = _fork_pool(workers)
    pending: dict[Future, int] = {}
    cursor = [0]  # the next job to submit (``jobs`` may grow by follow-ups)
    try:
        _fill(pool, fn, jobs, cursor, pending, IN_FLIGHT * workers)
        if meanwhile is not None:
            meanwhile()
        while pending:
            done, _ = wait(pending, return_when=FIRST_COMPLETED)
            for fut in sorted(done, key=pending.__getitem__):
                i = pending.pop(fut)
                result = _outcome(fut, jobs[i], lambda i=i: _in_flight(jobs, pending, i, workers))
                if then is not None:
                    jobs.extend(then(i, result))
                    _fill(pool, fn, jobs, cursor, pending, IN_FLIGHT * workers)
                yield i, result
            _fill(pool, fn, jobs, cursor, pending, IN_FLIGHT * workers)
        pool.shutdown(wait=True)
    except BaseException:  # Ctrl-C, SIGTERM, a job's error, or the caller stopped iterating
        _terminate(pool)
        raise


def _fill(pool, fn: Callable, jobs: list, cursor: list[int], pending: dict, limit: int) -> None:
    """Submit jobs until ``limit`` are in flight (lazily: a 300 000-job sweep queues a few)."""
    while len(pending) < limit and cursor[0] < len(jobs):
        pending[pool.submit(_call, fn, jobs[cursor[0]])] = cursor[0]
        cursor[0] += 1


def imap_unordered(
    fn: Callable,
    jobs: Sequence,
    workers: int,
    then: Then | None = None,
    meanwhile: Callable[[], Any] | None = None,
) -> Iterator[tuple[int, Any]]:
    """(index, fn(job)) for every job, in the order they finish; ``fn`` must be picklable.
    A job's exception (or its worker's death) is raised as :class:`JobError`. ``then(i,
    result)``: the jobs that job ``i``'s result makes possible (follow-ups), appended to
    ``jobs`` — a list, then — and run too, their indices continuing ``jobs``'.
    ``meanwhile()``: the caller's own work, done here once the workers have their first jobs
    (in this process: before them)."""
    if then is not None and not isinstance(jobs, list):
        raise TypeError("follow-up jobs are appended to `jobs`: pass a list")
    if workers <= 1 or (len(jobs) <= 1 and then is None):
        if meanwhile is not None:
            meanwhile()
        i = 0
        while i < len(jobs):
            try:
                result = fn(jobs[i])
            except Exception as exc:
                raise JobError([jobs[i]], exc) from exc
            if then is not None:
                jobs.extend(then(i, result))
            yield i, result
            i += 1
        return
    jobs = jobs if isinstance(jobs, list) else list(jobs)
    yield from _pooled(fn, jobs, workers, then, meanwhile)


@contextmanager
def in_background(fn: Callable, jobs: Sequence, workers: int) -> Iterator[Callable[[], list]]:
    """Start ``fn`` over ``jobs`` on ``workers`` forked processes — every worker forked and
    every job submitted on entry, so the caller's own work meanwhile (even on threads) forks
    nothing — and yield ``results()``, which waits and returns them in job order (a job's error
    or a worker's death as :class:`JobError`). On leaving by an exception (Ctrl-C included)
    the workers are stopped. With one worker the jobs run in ``results()``, in this process."""
    if workers <= 1 or len(jobs) <= 1:
        done: list[list] = []

        def here() -> list:
            if not done:
                done.append([r for _, r in imap_unordered(fn, jobs, 1)])
            return done[0]

        yield here
        return
    pool = _fork_pool(min(workers, len(jobs)))
    futures = [pool.submit(_call, fn, job) for job in jobs]

    def results() -> list:
        return [
            _outcome(fut, job, lambda job=job: [job])
            for job, fut in zip(jobs, futures, strict=True)
        ]

    try:
        yield results
        pool.shutdown(wait=True)
    except BaseException:
        _terminate(pool)
        raise

"""Jobs on a Dask cluster: ``--dask local`` (a LocalCluster of single-threaded worker
processes on this machine) or ``--dask tcp://HOST:PORT`` (a running scheduler, e.g. one
started by dask-jobqueue on a Slurm cluster; its workers need lbcl-mj installed and the
scenario and model files at the same paths).

The same contract as the process pool (studies/pool.py): results arrive as they finish, with
their job's index; follow-up jobs a result allows (``then``) are submitted as it arrives; a
job's exception is raised as :class:`~lbcl_mj.studies.pool.JobError` naming the job; on
leaving (done, an error, Ctrl-C) every queued future is cancelled and a cluster this module
started is closed. Every job runs with BLAS on one thread, as in the process pool, so the
executor never changes a number.
"""

from __future__ import annotations

import os
import threading
from collections.abc import Callable, Iterator
from typing import Any

from lbcl_mj.errors import ConfigError
from lbcl_mj.studies.pool import JobError, Then

DASK_TIMEOUT = 5  # [s] to reach a scheduler (Client's own timeout)
DASK_DEADLINE = 15.0  # [s] the whole connection to a scheduler, handshake included
MAX_LOCAL = 4 * (os.cpu_count() or 1)  # --dask local: at most this many worker processes


def check_dask_address(address: str | None) -> None:
    """A well-formed ``--dask`` value, checked before anything is made (reachability is
    checked when the command connects, :func:`reach_dask`)."""
    if address is None or address == "local":
        return
    from distributed.comm import parse_address

    try:
        parse_address(address)
        host_port = address.split("://")[-1]
        if ":" not in host_port:
            raise ValueError(f"missing port number in address {address!r}")
    except (ValueError, TypeError) as exc:
        raise ConfigError(
            f"--dask {address}: {exc}; expected 'local' or an address such as tcp://HOST:8786"
        ) from None


def connect(address, deadline: float | None = None):
    """A dask Client for ``address`` (an address, or a LocalCluster) within ``deadline``
    seconds in all — a scheduler that accepts the connection and never answers does not hang
    the command (Client's own timeout does not bound the handshake); ConfigError otherwise."""
    from dask.distributed import Client

    deadline = DASK_DEADLINE if deadline is None else deadline
    box: dict[str, Any] = {}

    def attempt() -> None:
        try:
            box["client"] = Client(address, timeout=min(DASK_TIMEOUT, deadline))
        except BaseException as exc:  # reported below, in the caller's thread
            box["error"] = exc

    thread = threading.Thread(target=attempt, daemon=True)
    thread.start()
    thread.join(deadline)
    name = address if isinstance(address, str) else "local"
    if thread.is_alive() or "client" not in box:
        why = (
            f"no answer within {deadline:g} s (handshake included)"
            if thread.is_alive()
            else f"cannot reach the scheduler ({box.get('error')})"
        )
        raise ConfigError(
            f"--dask {name}: {why}; expected 'local' or the address of a running scheduler, "
            "such as tcp://HOST:8786"
        )
    return box["client"]


def reach_dask(address: str | None):
    """Before any folder is made: the Client of a scheduler address, reached within the
    deadline, or the command stops in one line, exit 2; None for no address or "local" (the
    local cluster is started when the jobs run)."""
    check_dask_address(address)
    return connect(address) if address and address != "local" else None


def _one_thread(fn: Callable, job: Any) -> Any:
    """``fn(job)`` with BLAS on one thread (on a Dask worker, as in the process pool)."""
    from threadpoolctl import threadpool_limits

    with threadpool_limits(limits=1, user_api="blas"):
        return fn(job)


def imap_dask(
    fn: Callable,
    jobs: list,
    workers: int,
    address: str,
    client=None,
    then: Then | None = None,
) -> Iterator[tuple[int, Any]]:
    """(index, fn(job)) for every job, in the order they finish, on the cluster at
    ``address`` ("local": a LocalCluster of ``workers`` processes, never more than jobs nor
    :data:`MAX_LOCAL`); ``client``: one already connected (:func:`reach_dask`; its owner
    closes it). ``then(i, result)``: follow-up jobs, appended to ``jobs`` and submitted."""
    from dask.distributed import LocalCluster, as_completed

    cluster, own = None, client is None
    if own and address == "local":
        n = max(1, min(workers, len(jobs), MAX_LOCAL))
        cluster = LocalCluster(
            n_workers=n, threads_per_worker=1, processes=True, dashboard_address=None
        )
    try:
        client = client or connect(cluster or address)
    except ConfigError:
        if cluster is not None:
            cluster.close()
        raise
    index: dict[Any, int] = {}

    def submit(i: int) -> Any:
        fut = client.submit(_one_thread, fn, jobs[i], pure=False)
        index[fut] = i
        return fut

    pending = as_completed([submit(i) for i in range(len(jobs))])
    try:
        for fut in pending:
            i = index.pop(fut)
            try:
                result = fut.result()
            except (KeyboardInterrupt, SystemExit):
                raise
            except Exception as exc:
                raise JobError([jobs[i]], exc) from exc
            if then is not None:
                start = len(jobs)
                jobs.extend(then(i, result))
                for j in range(start, len(jobs)):
                    pending.add(submit(j))
            yield i, result
    finally:  # done, an error or Ctrl-C: nothing keeps running
        client.cancel(list(index))
        if own:
            client.close()
        if cluster is not None:
            cluster.close()

"""Where sweep tasks run: in the client, on a local process pool, or on a Dask cluster.

Every executor calls :func:`nwn.sweep.worker.run_task` and yields the results as tasks finish;
the client alone writes the run directories. On Linux the pool forks its workers from the
client, which has imported the simulator and compiled the base circuit by then (and runs no
threads: the progress bar's monitor thread is off), so workers start at once and share that
compilation; elsewhere a fork server that has imported the simulator starts them. On Ctrl-C
the pool is terminated; Dask futures are cancelled.
"""

from __future__ import annotations

import multiprocessing
import os
import re
import sys
from collections.abc import Iterator, Sequence

from nwn.errors import UsageError
from nwn.sweep.worker import Task, TaskResult, run_task, warm_up
from nwn_dsl.errors import Location

__all__ = ["available_cores", "dask_workers", "run_tasks"]

_HERE = Location("nwn sweep")
_ADDRESS = re.compile(r"^(tcp|tls|ws|wss|ucx)://[^\s/:]+(:\d+)?/?$")
#: Imported once by the fork server (not on Linux), so that pool workers start with the simulator loaded.
_PRELOAD = ["nwn.sweep.worker", "analysis"]


def available_cores() -> int:
    """Cores this process may use (the default ``--workers``).

    Returns
    -------
    int
    """
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:
        return max(1, os.cpu_count() or 1)


def _local(tasks: Sequence[Task]) -> Iterator[TaskResult]:
    for task in tasks:
        yield run_task(task)


def _pool(tasks: Sequence[Task], workers: int) -> Iterator[TaskResult]:
    if sys.platform == "linux":
        warm_up(tasks)
        ctx = multiprocessing.get_context("fork")
    else:
        ctx = multiprocessing.get_context("forkserver")
        ctx.set_forkserver_preload(_PRELOAD)
    pool = ctx.Pool(processes=workers)
    finished = False
    try:
        yield from pool.imap_unordered(run_task, tasks, chunksize=1)
        finished = True
    finally:
        if finished:
            pool.close()
        else:
            pool.terminate()
        pool.join()


def _client(scheduler: str):
    if not _ADDRESS.match(scheduler):
        raise UsageError(f"--scheduler expects a Dask scheduler address like tcp://HOST:PORT, got '{scheduler}'", _HERE)
    from nwn.errors import require

    distributed = require("distributed", "dask", "--scheduler")
    try:
        return distributed.Client(scheduler, timeout="10s", set_as_default=False)
    except (OSError, ValueError, TypeError) as exc:
        raise UsageError(f"--scheduler {scheduler}: cannot connect ({exc})", _HERE) from None


def dask_workers(scheduler: str) -> int:
    """Worker threads of the Dask cluster at ``scheduler`` (how many tasks run at once there).

    Parameters
    ----------
    scheduler : str
        ``tcp://HOST:PORT``.

    Returns
    -------
    int

    Raises
    ------
    UsageError
        Not an address, or the cluster cannot be reached.
    MissingDependency
        The ``dask`` extra is not installed.
    """
    client = _client(scheduler)
    try:
        return max(1, sum(client.nthreads().values()))
    finally:
        client.close()


def _dask(tasks: Sequence[Task], scheduler: str) -> Iterator[TaskResult]:
    from distributed import as_completed

    client = _client(scheduler)
    futures = [client.submit(run_task, task, pure=False) for task in tasks]
    try:
        with client.as_current():
            for future in as_completed(futures):
                yield future.result()
    finally:
        client.cancel([f for f in futures if not f.done()])
        client.close()


def run_tasks(tasks: Sequence[Task], workers: int, scheduler: str | None = None) -> Iterator[TaskResult]:
    """The results of ``tasks`` in completion order.

    Parameters
    ----------
    tasks : sequence of Task
    workers : int
        Processes of the local pool (1: in this process).
    scheduler : str, optional
        A Dask scheduler address instead of the pool.

    Returns
    -------
    iterator of TaskResult
    """
    if scheduler is not None:
        return _dask(tasks, scheduler)
    if workers <= 1 or len(tasks) <= 1:
        return _local(tasks)
    return _pool(tasks, min(workers, len(tasks)))

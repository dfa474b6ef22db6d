"""Many sessions at once: a local process pool by default, a Dask cluster on request.

:func:`run_jobs` runs jobs serially, on a process pool, or on a Dask
cluster given a scheduler address; every job is a pure function of its
fields, so the results are identical whichever way they ran.

With ``keep_going``, a session that raises, or whose worker process dies,
is reported as a :class:`~cocreate_ma.studies.result.SessionFailure` and the
others go on. An interrupt (SIGINT, or SIGTERM under
:func:`cocreate_ma.session.sigterm_interrupts`) stops the local workers at
once, so none is left behind; the results that arrived before it have
already been passed to ``on_result``.
"""

from __future__ import annotations

import contextlib
import os
import signal
from collections.abc import Callable, Sequence
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from multiprocessing import get_context
from typing import Any, TypeVar

from cocreate_ma.studies.job import Job, run_job, run_job_safe
from cocreate_ma.studies.result import SessionFailure, SessionResult

__all__ = ["map_local", "run_jobs"]

Outcome = SessionResult | SessionFailure
T = TypeVar("T")
R = TypeVar("R")


def _worker_init() -> None:
    """In each pool worker: leave SIGINT to the parent, and die with it.

    The parent stops the workers itself on an interrupt; a worker that also
    caught the terminal's Ctrl-C would print a traceback per session. On
    Linux a worker is also sent SIGTERM if the parent dies without cleaning up.
    """
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    with contextlib.suppress(Exception):
        import ctypes

        pr_set_pdeathsig = 1
        ctypes.CDLL("libc.so.6", use_errno=True).prctl(pr_set_pdeathsig, signal.SIGTERM)


def _new_pool(workers: int) -> ProcessPoolExecutor:
    # spawn, not fork: a forked pybullet client or BLAS pool is no one's to share.
    return ProcessPoolExecutor(
        max_workers=workers, mp_context=get_context("spawn"), initializer=_worker_init
    )


def run_jobs(
    jobs: Sequence[Job],
    *,
    workers: int | None = None,
    scheduler: str | None = None,
    on_result: Callable[[int, Outcome], None] | None = None,
    keep_going: bool = False,
) -> list[SessionResult]:
    """Run every job; the successful results, in job order.

    Args:
        jobs: What to run.
        workers: Local processes (default: the CPU count; 1 runs in this process).
        scheduler: A Dask scheduler address (``tcp://host:8786``) or a
            ``distributed.Client``; when given, jobs run on that cluster.
        on_result: Called with (job index, result) as results arrive; with
            ``keep_going``, also with each failed job's :class:`SessionFailure`.
        keep_going: Record a failing session and go on (see the module
            docstring); without it the first failure propagates.
    """
    task: Callable[[Job], Outcome] = run_job_safe if keep_going else run_job
    results: list[SessionResult | None] = [None] * len(jobs)

    def arrived(i: int, result: Outcome) -> None:
        if isinstance(result, SessionResult):
            results[i] = result
        if on_result:
            on_result(i, result)

    if scheduler is not None:
        _run_dask(jobs, scheduler, task, arrived)
    else:
        workers = workers or os.cpu_count() or 1
        if workers == 1 or len(jobs) <= 1:
            for i, job in enumerate(jobs):
                arrived(i, task(job))
        else:
            _run_pool(jobs, workers, task, arrived, keep_going)
    return [r for r in results if r is not None]


def map_local(func: Callable[[T], R], items: Sequence[T], workers: int | None = None) -> list[R]:
    """``[func(x) for x in items]`` on local worker processes, in order.

    For the work around a sweep that is not a session (a report's figures):
    the same spawned workers as the sweep's, stopped at once on an interrupt.
    ``func`` must be a module-level function. With one worker or one item it
    runs in this process; the first exception propagates.
    """
    workers = min(workers or os.cpu_count() or 1, len(items))
    if workers <= 1:
        return [func(x) for x in items]
    pool = _new_pool(workers)
    try:
        out = [f.result() for f in [pool.submit(func, x) for x in items]]
    except BaseException:
        _stop(pool)
        raise
    pool.shutdown(wait=True)
    return out


def _run_pool(
    jobs: Sequence[Job],
    workers: int,
    task: Callable[[Job], Outcome],
    arrived: Callable[[int, Outcome], None],
    keep_going: bool = False,
) -> None:
    """Run ``jobs`` on a pool; with ``keep_going``, survive a worker that dies.

    A worker that dies (a crash in C code, ``os._exit``) breaks the whole
    pool, and every job in flight fails with it. The jobs in flight are then
    run again one at a time, each in a pool of its own, so that only the
    job that kills its worker is recorded as failed; the rest go on in a
    new pool.
    """
    queue = list(range(len(jobs)))
    while queue:
        suspects = _pool_pass(jobs, workers, task, arrived, queue)
        if suspects and not keep_going:
            raise BrokenProcessPool("a worker process died")
        for i in suspects:
            arrived(i, _alone(task, jobs[i]))


def _pool_pass(
    jobs: Sequence[Job],
    workers: int,
    task: Callable[[Job], Outcome],
    arrived: Callable[[int, Outcome], None],
    queue: list[int],
) -> list[int]:
    """Take jobs from ``queue`` until it is empty or the pool breaks; the jobs then in flight."""
    pool = _new_pool(workers)
    running: dict[Future[Outcome], int] = {}
    try:
        # At most one job waiting per worker: an interrupt then loses no queue,
        # and results arrive in roughly job order.
        while queue and len(running) < 2 * workers:
            i = queue.pop(0)
            running[pool.submit(task, jobs[i])] = i
        while running:
            done, _ = wait(running, return_when=FIRST_COMPLETED)
            for future in done:
                i = running.pop(future)
                try:
                    outcome = future.result()
                except BrokenProcessPool:
                    _stop(pool)
                    return sorted([i, *running.values()])
                arrived(i, outcome)
                if queue:
                    j = queue.pop(0)
                    running[pool.submit(task, jobs[j])] = j
    except BaseException:
        _stop(pool)
        raise
    pool.shutdown(wait=True)
    return []


def _alone(task: Callable[[Job], Outcome], job: Job) -> Outcome:
    """Run one job in a pool of its own; a dying worker becomes an error record."""
    pool = _new_pool(1)
    try:
        return pool.submit(task, job).result()
    except BrokenProcessPool:
        return SessionFailure("BrokenProcessPool: the worker process died running this session")
    except BaseException:
        _stop(pool)
        raise
    finally:
        pool.shutdown(wait=True)


def _stop(pool: ProcessPoolExecutor) -> None:
    """Stop a pool's workers now (an interrupt): cancel what waits, end what runs."""
    processes = list(getattr(pool, "_processes", {}).values())
    pool.shutdown(wait=False, cancel_futures=True)
    for process in processes:
        process.terminate()
    for process in processes:
        process.join(timeout=5)
        if process.is_alive():
            process.kill()


def _run_dask(
    jobs: Sequence[Job],
    scheduler: Any,
    task: Callable[[Job], Outcome],
    arrived: Callable[[int, Outcome], None],
) -> None:
    try:
        from distributed import Client, as_completed
    except ImportError as exc:  # pragma: no cover - depends on the install
        raise RuntimeError("Dask sweeps need `pip install 'cocreate_ma[dask]'`") from exc
    client = scheduler if isinstance(scheduler, Client) else Client(scheduler)
    futures: list[Any] = []
    try:
        # pure=False: jobs with equal fields must still each run (Dask would merge them).
        futures = client.map(task, list(jobs), pure=False)
        index = {f.key: i for i, f in enumerate(futures)}
        for future in as_completed(futures):
            arrived(index[future.key], future.result())
    except BaseException:
        client.cancel(futures)  # the cluster's workers stay; our tasks leave them
        raise
    finally:
        if client is not scheduler:
            client.close()

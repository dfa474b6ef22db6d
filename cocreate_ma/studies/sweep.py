"""Many sessions: a local process pool by default, Dask for clusters.

A :class:`Job` names a scenario, a seed, and optionally another player for
either seat (how conditions and baselines are made). :func:`run_job` runs
it and returns a small, JSON-ready summary: which games were reciprocated (and in the
time-shift surrogate, the chance baseline: ``games_shifted``),
how many cycles, new candidate games, the seats' players with their
parameters, what they did, and the session's co-creation funnel
(``diagnose``, :func:`cocreate_ma.analysis.diagnose.diagnose`).
:func:`run_jobs` runs many, serially, on a process pool, or on a Dask
cluster given a scheduler address; every job is a pure function of its
fields, so the results are identical whichever way they ran.

With ``keep_going``, a session that raises, or whose worker process dies,
is reported as an error record (``{"error": ..., "traceback": ...}``) and
the others go on. An interrupt
(SIGINT, or SIGTERM under :func:`cocreate_ma.session.sigterm_interrupts`) stops the local
workers at once, so none is left behind; the results that arrived before it
have already been passed to ``on_result``.
"""

from __future__ import annotations

import contextlib
import math
import os
import signal
import traceback
from collections.abc import Callable, Mapping, Sequence
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass
from multiprocessing import get_context
from typing import Any

import numpy as np

from cocreate_ma.record.measures import (
    ENTROPY_WINDOW,
    action_entropy,
    decisions,
    windowed_entropy,
)

SeatOverride = tuple[str, Mapping[str, Any]] | None


@dataclass(frozen=True)
class Job:
    """One session to run.

    Attributes:
        scenario: Scenario name or path.
        seed: The session's seed.
        label: The condition this job belongs to (free text).
        duration_s: Simulated seconds, or None for the scenario's.
        seats: Per seat, None (the scenario's player) or (player, params).
        out_dir: Where to write the trajectory, or None to keep nothing.
        decisions: With ``out_dir``, also write every decision's snapshot
            (``decisions.parquet``, :mod:`cocreate_ma.record.decisions`; about 0.6 MB
            per 3-minute session of one agent).
    """

    scenario: str
    seed: int
    label: str = ""
    duration_s: float | None = None
    seats: tuple[SeatOverride, SeatOverride] = (None, None)
    out_dir: str | None = None
    decisions: bool = False


def job_durations(jobs: Sequence[Job]) -> list[float]:
    """Each job's simulated seconds (its own, or its scenario's)."""
    from cocreate_ma import scenario

    of: dict[str, float] = {}
    for job in jobs:
        if job.duration_s is None and job.scenario not in of:
            of[job.scenario] = scenario.load(job.scenario).duration_s
    return [of[j.scenario] if j.duration_s is None else j.duration_s for j in jobs]


def run_job(job: Job) -> dict[str, Any]:
    """Run one job; return its summary (see the module docstring)."""
    from cocreate_ma import games, scenario
    from cocreate_ma.analysis.diagnose import diagnose
    from cocreate_ma.players import registry as roster
    from cocreate_ma.session import SessionOptions, run_scenario

    spec = scenario.load(job.scenario)
    players = [
        seat.build() if override is None else roster.build(override[0], dict(override[1]))
        for seat, override in zip(spec.seats, job.seats, strict=True)
    ]
    # overwrite: a job runs from its seed, so what an interrupted attempt left is replaced.
    meta = {"label": job.label, "seats": _seat_names(spec, job)}
    options = SessionOptions(
        out_dir=job.out_dir, meta=meta, decisions=job.decisions, overwrite=True
    )
    trajectory = run_scenario(spec, job.seed, players, options, duration_s=job.duration_s)
    catalogue = games.detect(trajectory)
    per_game: dict[str, dict[str, Any]] = {}
    for name in games.DETECTORS:
        runs = [d for d in catalogue.detections if d.game == name]
        per_game[name] = {
            "reciprocated": any(d.reciprocated for d in runs),
            "max_cycles": max((d.n_cycles for d in runs), default=0),
            "reciprocated_runs": sum(d.reciprocated for d in runs),
            "second_vs_first": _second_vs_first(runs),
        }
    return {
        "label": job.label,
        "scenario": spec.id,
        "seed": job.seed,
        "seats": _seat_names(spec, job),
        "seat_params": [
            dict(seat.params if override is None else override[1])
            for seat, override in zip(spec.seats, job.seats, strict=True)
        ],
        "sim_s": float(trajectory.column("t_s")[-1]),
        "games": per_game,
        "games_shifted": _shifted(trajectory),
        "new_candidates": sum(c.matches is None for c in catalogue.candidates),
        "longest_run": _longest_run(catalogue),
        "actions": [action_stats(trajectory, s) for s in (0, 1)],
        "diagnose": diagnose(trajectory, catalogue),
    }


def _longest_run(catalogue: Any) -> dict[str, Any] | None:
    """The reciprocated run with the most cycles (ties: the earliest): game and cycle times."""
    runs = [d for d in catalogue.detections if d.reciprocated]
    if not runs:
        return None
    best = max(runs, key=lambda d: (d.n_cycles, -d.start_s))
    return {"game": best.game, "cycles": [[c.start_s, c.end_s] for c in best.cycles]}


def _shifted(trajectory: Any) -> dict[str, bool] | None:
    """Per game: reciprocated in the session's time-shift surrogate (chance baseline).

    None for a session too short to shift (see :mod:`cocreate_ma.games.chance`).
    """
    from cocreate_ma.games import DETECTORS
    from cocreate_ma.games.chance import MIN_SHIFT_S, detect_shifted

    t = trajectory.column("t_s")
    if len(t) < 2 or (t[-1] - t[0]) / 2 <= MIN_SHIFT_S + 1.0:
        return None
    found = detect_shifted(trajectory).detections
    return {name: any(d.reciprocated for d in found if d.game == name) for name in DETECTORS}


def _seat_names(spec: Any, job: Job) -> list[str]:
    return [
        seat.player if override is None else override[0]
        for seat, override in zip(spec.seats, job.seats, strict=True)
    ]


def _second_vs_first(runs: Sequence[Any]) -> dict[str, float | None] | None:
    """For the first reciprocated run with agent values: cycle 2 minus cycle 1."""
    for d in runs:
        if not d.reciprocated or not d.cycles[0].agent:
            continue
        seat, first = next(iter(d.cycles[0].agent.items()))
        second = d.cycles[1].agent.get(seat, {})
        diffs = {f"{k}_diff": second.get(k, math.nan) - v for k, v in first.items()}
        return {k: (None if math.isnan(v) else v) for k, v in diffs.items()}
    return None


def action_stats(trajectory: Any, seat: int) -> dict[str, Any]:
    """Distinct grid actions a seat chose and their entropy (bits), from its infos.

    Uses the ``action_index`` the agent and the random player report at each
    decision (:func:`cocreate_ma.record.measures.decisions`); players that do not
    report one get None. Also the entropy over each run of
    :data:`~cocreate_ma.record.measures.ENTROPY_WINDOW` consecutive decisions
    (``entropy_bits_per_window``; one a second: 30 s windows).
    """
    if f"seat{seat}_action_index" not in trajectory.table.column_names:
        return {
            "distinct": None,
            "entropy_bits": None,
            "decisions": 0,
            "entropy_bits_per_window": [],
        }
    _, index = decisions(trajectory, seat)
    return {
        "distinct": float(np.unique(index).size),
        "entropy_bits": action_entropy(index),
        "decisions": int(index.size),
        "entropy_bits_per_window": windowed_entropy(index, ENTROPY_WINDOW),
    }


def run_job_safe(job: Job) -> dict[str, Any]:
    """:func:`run_job`, with an exception returned as ``{"error", "traceback"}``."""
    try:
        return run_job(job)
    except Exception as exc:
        return {"error": f"{type(exc).__name__}: {exc}", "traceback": traceback.format_exc()}


def check_jobs(jobs: Sequence[Job]) -> None:
    """Load every scenario, build every distinct seat and load the detectors, here and now.

    A plugin that does not import fails the study before any session runs,
    instead of failing each session in the pool.

    Raises:
        Whatever loading or building raises (``ScenarioError``, ``PlayerError``, ...).
    """
    from cocreate_ma import games, scenario
    from cocreate_ma.players import registry as roster

    seen: set[str] = set()
    for job in jobs:
        key = repr((job.scenario, job.seats))
        if key in seen:
            continue
        seen.add(key)
        spec = scenario.load(job.scenario)
        for seat, override in zip(spec.seats, job.seats, strict=True):
            if override is None:
                seat.build()
            else:
                roster.build(override[0], dict(override[1]))
    games._all_detectors()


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


def run_jobs(
    jobs: Sequence[Job],
    *,
    workers: int | None = None,
    scheduler: str | None = None,
    on_result: Callable[[int, dict[str, Any]], None] | None = None,
    keep_going: bool = False,
) -> list[dict[str, Any]]:
    """Run every job; the successful results, in job order.

    Args:
        jobs: What to run.
        workers: Local processes (default: the CPU count; 1 runs in this process).
        scheduler: A Dask scheduler address (``tcp://host:8786``) or a
            ``distributed.Client``; when given, jobs run on that cluster.
        on_result: Called with (job index, result) as results arrive; with
            ``keep_going``, also with each failed job's error record.
        keep_going: Record a failing session and go on (see the module
            docstring); without it the first failure propagates.
    """
    task = run_job_safe if keep_going else run_job
    results: list[dict[str, Any] | None] = [None] * len(jobs)

    def arrived(i: int, result: dict[str, Any]) -> None:
        if "error" not in result:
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


def _run_pool(
    jobs: Sequence[Job],
    workers: int,
    task: Callable[[Job], dict[str, Any]],
    arrived: Callable[[int, dict[str, Any]], None],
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
    task: Callable[[Job], dict[str, Any]],
    arrived: Callable[[int, dict[str, Any]], None],
    queue: list[int],
) -> list[int]:
    """Take jobs from ``queue`` until it is empty or the pool breaks; the jobs then in flight."""
    # spawn, not fork: a forked pybullet client or BLAS pool is no one's to share.
    pool = ProcessPoolExecutor(
        max_workers=workers, mp_context=get_context("spawn"), initializer=_worker_init
    )
    running: dict[Future[dict[str, Any]], int] = {}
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


def _alone(task: Callable[[Job], dict[str, Any]], job: Job) -> dict[str, Any]:
    """Run one job in a pool of its own; a dying worker becomes an error record."""
    pool = ProcessPoolExecutor(
        max_workers=1, mp_context=get_context("spawn"), initializer=_worker_init
    )
    try:
        return pool.submit(task, job).result()
    except BrokenProcessPool:
        return {
            "error": "BrokenProcessPool: the worker process died running this session",
            "traceback": "",
        }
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
    task: Callable[[Job], dict[str, Any]],
    arrived: Callable[[int, dict[str, Any]], None],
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

"""Many sessions: a local process pool by default, Dask for clusters.

A :class:`Job` names a scenario, a seed, and optionally another player for
either seat (how conditions and baselines are made). :func:`run_job` runs
it and returns a small, JSON-ready summary: which games were reciprocated (and in the
time-shift surrogate, the chance baseline: ``games_shifted``),
how many cycles, new candidate games, the seats' players with their
parameters, what they did, and the session's co-creation funnel
(``diagnose``, :func:`cocreate_ma.diagnose.diagnose`).
:func:`run_jobs` runs many, serially, on a process pool, or on a Dask
cluster given a scheduler address; every job is a pure function of its
fields, so the results are identical whichever way they ran.
"""

from __future__ import annotations

import math
import os
from collections import Counter
from collections.abc import Callable, Mapping, Sequence
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass
from multiprocessing import get_context
from typing import Any

import numpy as np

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
    """

    scenario: str
    seed: int
    label: str = ""
    duration_s: float | None = None
    seats: tuple[SeatOverride, SeatOverride] = (None, None)
    out_dir: str | None = None


def run_job(job: Job) -> dict[str, Any]:
    """Run one job; return its summary (see the module docstring)."""
    from cocreate_ma import games, roster, scenario
    from cocreate_ma.diagnose import diagnose
    from cocreate_ma.session import run_session

    spec = scenario.load(job.scenario)
    players = [
        seat.build() if override is None else roster.build(override[0], dict(override[1]))
        for seat, override in zip(spec.seats, job.seats, strict=True)
    ]
    env = spec.make_env(duration_s=job.duration_s)
    meta = {
        "scenario": spec.as_dict(),
        "label": job.label,
        "seats": _seat_names(spec, job),
        "duration_s": env.max_cycles / env.world.config.control_hz,
    }
    try:
        trajectory = run_session(env, players, job.seed, out_dir=job.out_dir, meta=meta)
    finally:
        env.close()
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
        "actions": [action_stats(trajectory, s) for s in (0, 1)],
        "diagnose": diagnose(trajectory, catalogue),
    }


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
    decision; players that do not report one get None.
    """
    name = f"seat{seat}_action_index"
    if name not in trajectory.table.column_names:
        return {"distinct": None, "entropy_bits": None, "decisions": 0}
    decided = f"seat{seat}_decided"
    index = trajectory.column(name)
    if decided in trajectory.table.column_names:
        index = index[trajectory.column(decided) > 0.5]
    else:  # one decision per change of index
        index = index[~np.isnan(index)]
        index = index[np.r_[True, index[1:] != index[:-1]]] if index.size else index
    index = index[~np.isnan(index)]
    counts = np.array(list(Counter(index.astype(int).tolist()).values()), dtype=float)
    p = counts / counts.sum() if counts.size else counts
    return {
        "distinct": float(len(counts)),
        "entropy_bits": float(-(p * np.log2(p)).sum()) if p.size else 0.0,
        "decisions": int(index.size),
    }


def run_jobs(
    jobs: Sequence[Job],
    *,
    workers: int | None = None,
    scheduler: str | None = None,
    on_result: Callable[[int, dict[str, Any]], None] | None = None,
) -> list[dict[str, Any]]:
    """Run every job; results in job order.

    Args:
        jobs: What to run.
        workers: Local processes (default: the CPU count; 1 runs in this process).
        scheduler: A Dask scheduler address (``tcp://host:8786``) or a
            ``distributed.Client``; when given, jobs run on that cluster.
        on_result: Called with (job index, result) as results arrive.
    """
    if scheduler is not None:
        return _run_dask(jobs, scheduler, on_result)
    workers = workers or os.cpu_count() or 1
    results: list[dict[str, Any] | None] = [None] * len(jobs)
    if workers == 1 or len(jobs) <= 1:
        for i, job in enumerate(jobs):
            results[i] = run_job(job)
            if on_result:
                on_result(i, results[i])  # type: ignore[arg-type]
    else:
        # spawn, not fork: a forked pybullet client or BLAS pool is no one's to share.
        with ProcessPoolExecutor(max_workers=workers, mp_context=get_context("spawn")) as pool:
            futures = {pool.submit(run_job, job): i for i, job in enumerate(jobs)}
            from concurrent.futures import as_completed

            for future in as_completed(futures):
                i = futures[future]
                results[i] = future.result()
                if on_result:
                    on_result(i, results[i])  # type: ignore[arg-type]
    return [r for r in results if r is not None]


def _run_dask(
    jobs: Sequence[Job],
    scheduler: Any,
    on_result: Callable[[int, dict[str, Any]], None] | None,
) -> list[dict[str, Any]]:
    try:
        from distributed import Client, as_completed
    except ImportError as exc:  # pragma: no cover - depends on the install
        raise RuntimeError("Dask sweeps need `pip install 'cocreate_ma[dask]'`") from exc
    client = scheduler if isinstance(scheduler, Client) else Client(scheduler)
    try:
        # pure=False: jobs with equal fields must still each run (Dask would merge them).
        futures = client.map(run_job, list(jobs), pure=False)
        index = {f.key: i for i, f in enumerate(futures)}
        results: list[dict[str, Any] | None] = [None] * len(jobs)
        for future in as_completed(futures):
            i = index[future.key]
            results[i] = future.result()
            if on_result:
                on_result(i, results[i])  # type: ignore[arg-type]
        return [r for r in results if r is not None]
    finally:
        if client is not scheduler:
            client.close()

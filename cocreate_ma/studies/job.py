"""One session of a study: a :class:`Job`, and :func:`run_job`, which runs and summarises it.

A job names a scenario, a seed, and optionally another player for either
seat (how a study's cells and baselines are made), and the plugin detectors
to run besides the registered ones. :func:`run_job` runs it and returns a
:class:`~cocreate_ma.studies.result.SessionResult`: which games were
reciprocated (and in the time-shift surrogate, the chance baseline), how
many cycles, new candidate games, the seats' players with their parameters,
what they did, and the session's co-creation funnel
(:func:`cocreate_ma.analysis.diagnose.diagnose`). A job is a pure function
of its fields, so its result is the same wherever it runs.
"""

from __future__ import annotations

import dataclasses
import math
import traceback
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from types import MappingProxyType
from typing import Any

import numpy as np

from cocreate_ma.record.measures import (
    ENTROPY_WINDOW,
    action_entropy,
    decisions,
    windowed_entropy,
)
from cocreate_ma.studies.result import GameOutcome, SessionFailure, SessionResult

__all__ = [
    "CHECKPOINTS_S",
    "Job",
    "SeatOverride",
    "action_stats",
    "check_jobs",
    "job_durations",
    "run_job",
    "run_job_safe",
]

SeatOverride = tuple[str, Mapping[str, Any]] | None
#: Session times (s) at which a seat's distinct actions so far are counted.
CHECKPOINTS_S = (30, 60, 120, 180)


@dataclass(frozen=True)
class Job:
    """One session to run.

    Attributes:
        scenario: Scenario name or path.
        seed: The session's seed.
        label: The study cell this job belongs to (free text).
        duration_s: Simulated seconds, or None for the scenario's.
        seats: Per seat, None (the scenario's player) or (player, params).
        world: A named world instead of the scenario's, or None.
        out_dir: Where to write the trajectory, or None to keep nothing.
        decisions: With ``out_dir``, also write every decision's snapshot
            (``decisions.parquet``, :mod:`cocreate_ma.record.decisions`; about 0.6 MB
            per 3-minute session of one agent).
        detectors: Plugin detectors (``"module:attr"``) to load and run
            besides the registered ones and the entry-point plugins.
        plugin_path: Directories to look for ``detectors`` and players in.
    """

    scenario: str
    seed: int
    label: str = ""
    duration_s: float | None = None
    seats: tuple[SeatOverride, SeatOverride] = (None, None)
    world: str | None = None
    out_dir: str | None = None
    decisions: bool = False
    detectors: tuple[str, ...] = ()
    plugin_path: tuple[str, ...] = ()


def job_durations(jobs: Sequence[Job]) -> list[float]:
    """Each job's simulated seconds (its own, or its scenario's)."""
    from cocreate_ma import scenario

    of: dict[str, float] = {}
    for job in jobs:
        if job.duration_s is None and job.scenario not in of:
            of[job.scenario] = scenario.load(job.scenario).duration_s
    return [of[j.scenario] if j.duration_s is None else j.duration_s for j in jobs]


def register_detectors(job: Job) -> None:
    """Load and register the job's plugin detectors, in this process.

    Raises:
        cocreate_ma.games.DetectorError: One that cannot be loaded (one line).
    """
    from cocreate_ma import games
    from cocreate_ma.players import registry

    with registry.plugin_path(list(job.plugin_path)):
        for target in job.detectors:
            games.register(*games.load(target))


def run_job(job: Job) -> SessionResult:
    """Run one job; return its summary (see the module docstring)."""
    from cocreate_ma import games, scenario
    from cocreate_ma.analysis.diagnose import diagnose
    from cocreate_ma.players import registry as roster
    from cocreate_ma.session import SessionOptions, run_scenario

    register_detectors(job)
    spec = scenario.load(job.scenario)
    if job.world is not None:
        spec = dataclasses.replace(spec, env=MappingProxyType({**spec.env, "world": job.world}))
    with roster.plugin_path(list(job.plugin_path)):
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
    # A plugin that failed on this record has no outcome: its line in ``skipped`` says why.
    per_game = {
        name: _outcome([d for d in catalogue.detections if d.game == name])
        for name in games.names()
        if name not in catalogue.failed
    }
    return SessionResult(
        label=job.label,
        scenario=spec.id,
        seed=job.seed,
        seats=tuple(_seat_names(spec, job)),
        seat_params=tuple(
            dict(seat.params if override is None else override[1])
            for seat, override in zip(spec.seats, job.seats, strict=True)
        ),
        sim_s=float(trajectory.column("t_s")[-1]),
        games=per_game,
        games_shifted=_shifted(trajectory, list(per_game)),
        new_candidates=sum(c.matches is None for c in catalogue.candidates),
        longest_run=_longest_run(catalogue),
        actions=tuple(action_stats(trajectory, s) for s in (0, 1)),
        diagnose=diagnose(trajectory, catalogue),
        skipped=tuple(catalogue.skipped),
    )


def _outcome(runs: Sequence[Any]) -> GameOutcome:
    return GameOutcome(
        reciprocated=any(d.reciprocated for d in runs),
        max_cycles=max((d.n_cycles for d in runs), default=0),
        reciprocated_runs=sum(d.reciprocated for d in runs),
        second_vs_first=_second_vs_first(runs),
    )


def _longest_run(catalogue: Any) -> dict[str, Any] | None:
    """The reciprocated run with the most cycles (ties: the earliest): game and cycle times."""
    runs = [d for d in catalogue.detections if d.reciprocated]
    if not runs:
        return None
    best = max(runs, key=lambda d: (d.n_cycles, -d.start_s))
    return {"game": best.game, "cycles": [[c.start_s, c.end_s] for c in best.cycles]}


def _shifted(trajectory: Any, names: Sequence[str]) -> dict[str, bool] | None:
    """Per game: reciprocated in the session's time-shift surrogate (chance baseline).

    None for a session too short to shift (see :mod:`cocreate_ma.games.chance`).
    """
    from cocreate_ma.games.chance import MIN_SHIFT_S, detect_shifted

    t = trajectory.column("t_s")
    if len(t) < 2 or (t[-1] - t[0]) / 2 <= MIN_SHIFT_S + 1.0:
        return None
    found = detect_shifted(trajectory).detections
    return {name: any(d.reciprocated for d in found if d.game == name) for name in names}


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
    (``entropy_bits_per_window``; one a second: 30 s windows), and the distinct
    actions of the decisions before each of :data:`CHECKPOINTS_S` that the
    session reached (``distinct_by_s``).
    """
    if f"seat{seat}_action_index" not in trajectory.table.column_names:
        return {
            "distinct": None,
            "entropy_bits": None,
            "decisions": 0,
            "entropy_bits_per_window": [],
            "distinct_by_s": {},
        }
    rows, index = decisions(trajectory, seat)
    t_s = trajectory.column("t_s")
    t, end = t_s[rows], float(t_s[-1])
    return {
        "distinct": float(np.unique(index).size),
        "entropy_bits": action_entropy(index),
        "decisions": int(index.size),
        "entropy_bits_per_window": windowed_entropy(index, ENTROPY_WINDOW),
        "distinct_by_s": {
            str(c): int(np.unique(index[t < c]).size) for c in CHECKPOINTS_S if c <= end + 1e-9
        },
    }


def run_job_safe(job: Job) -> SessionResult | SessionFailure:
    """:func:`run_job`, with an exception returned as a :class:`SessionFailure`."""
    try:
        return run_job(job)
    except Exception as exc:
        return SessionFailure(f"{type(exc).__name__}: {exc}", traceback.format_exc())


def check_jobs(jobs: Sequence[Job]) -> None:
    """Load every scenario, build every distinct seat and load the detectors, here and now.

    A plugin that does not import fails the study before any session runs,
    instead of failing each session in the pool.

    Raises:
        Whatever loading or building raises (``ScenarioError``, ``PlayerError``,
        ``DetectorError``, ...).
    """
    from cocreate_ma import games, scenario
    from cocreate_ma.players import registry as roster

    seen: set[str] = set()
    for job in jobs:
        key = repr((job.scenario, job.seats, job.detectors, job.plugin_path))
        if key in seen:
            continue
        seen.add(key)
        spec = scenario.load(job.scenario)
        with roster.plugin_path(list(job.plugin_path)):
            for seat, override in zip(spec.seats, job.seats, strict=True):
                if override is None:
                    seat.build()
                else:
                    roster.build(override[0], dict(override[1]))
        register_detectors(job)
    games.names()

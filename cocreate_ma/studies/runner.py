"""The one runner of a study's sessions, locally or on Dask, kept on disk as they finish.

With a study directory the directory is checked first and each finished
session is appended to ``results.jsonl`` at once
(:mod:`cocreate_ma.studies.results`); a progress line shows done/total, rate
and ETA; a failing session is recorded with its error and the others go on;
SIGINT or SIGTERM stop the workers and keep every finished session;
``resume`` runs only what is missing.
"""

from __future__ import annotations

import sys
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from cocreate_ma.session import sigterm_interrupts
from cocreate_ma.studies import results as results_file
from cocreate_ma.studies.definition import Study
from cocreate_ma.studies.job import Job, check_jobs, job_durations, register_detectors
from cocreate_ma.studies.plan import RunOptions, check_games, check_seats
from cocreate_ma.studies.plan import jobs as plan_jobs
from cocreate_ma.studies.pool import run_jobs
from cocreate_ma.studies.progress import Progress
from cocreate_ma.studies.result import SessionFailure, SessionResult

__all__ = ["StudyError", "run", "run_study"]


class StudyError(ValueError):
    """A study that cannot run or produced nothing: one line for the user."""


def run_study(
    jobs: Sequence[Job],
    kind: str,
    options: Mapping[str, Any],
    *,
    out: Path | None = None,
    resume: bool = False,
    workers: int | None = None,
    scheduler: str | None = None,
    quiet: bool = False,
    definition: Mapping[str, Any] | None = None,
) -> tuple[list[SessionResult], list[dict[str, Any]]]:
    """Run a study's jobs robustly (see the module docstring); (results, failures).

    Args:
        jobs: The sessions.
        kind: What the study is (recorded in ``results.jsonl``'s header).
        options: The options that define it (a resumed study must have the same).
        out: The study directory, or None to keep nothing on disk.
        resume: Run only the jobs ``out`` does not hold yet.
        workers: Local processes (default: the CPU count).
        scheduler: A Dask scheduler address, to run on a cluster instead.
        quiet: No progress line.
        definition: What the study is (recorded in ``study.json``).

    Returns:
        The results in job order, and the failures as ``{"index", "error", ...}``.

    Raises:
        StudyError: A study directory that cannot be used, ``resume`` without
            ``out``, or every session failed (one line each).
    """
    try:
        check_jobs(jobs)
    except Exception as exc:  # a scenario, player or detector that cannot be loaded
        raise StudyError(getattr(exc, "line", None) or str(exc)) from exc
    store = None
    if out is not None:
        meta = {"kind": kind, "options": dict(options)}
        if definition is not None:
            meta["study"] = dict(definition)
        try:
            store = results_file.ResultsFile(out, jobs, meta, resume=resume)
        except results_file.StudyDirError as exc:
            raise StudyError(str(exc)) from exc
    elif resume:
        raise StudyError("--resume needs --out DIR (the study to continue)")
    done = store.done() if store is not None else {}
    todo = [i for i in range(len(jobs)) if i not in done]
    kept: dict[int, SessionResult] = dict(done)
    failures: dict[int, dict[str, Any]] = {}
    progress = Progress(job_durations(jobs), list(done), quiet=quiet)

    def arrived(k: int, outcome: SessionResult | SessionFailure) -> None:
        i = todo[k]
        if store is not None:
            store.append(i, outcome)
        if isinstance(outcome, SessionFailure):
            failures[i] = {"index": i, "error": outcome.error, "traceback": outcome.traceback}
        else:
            kept[i] = outcome
        progress.update(i, failed=isinstance(outcome, SessionFailure))

    try:
        with sigterm_interrupts():
            run_jobs(
                [jobs[i] for i in todo],
                workers=workers,
                scheduler=scheduler,
                on_result=arrived,
                keep_going=True,
            )
    except KeyboardInterrupt:
        progress.close()
        where = f" in {store.path}; continue with --resume" if store is not None else ""
        print(
            f"cocreate: stopped: {len(kept)} of {len(jobs)} sessions kept{where}", file=sys.stderr
        )
        raise
    finally:
        if store is not None:
            store.close()
    progress.close()
    for f in failures.values():
        print(
            f"cocreate: session {f['index']} ({_job_text(jobs[f['index']])}) failed: {f['error']}",
            file=sys.stderr,
        )
    if jobs and not kept:
        raise StudyError(
            f"every session failed ({len(failures)} of {len(jobs)}): nothing to report"
        )
    return [kept[i] for i in sorted(kept)], [failures[i] for i in sorted(failures)]


def _job_text(job: Job) -> str:
    return f"{job.label or job.scenario}, seed {job.seed}"


def run(
    study: Study,
    options: RunOptions | None = None,
    *,
    out: Path | None = None,
    resume: bool = False,
    workers: int | None = None,
    scheduler: str | None = None,
    quiet: bool = False,
) -> tuple[list[Job], list[SessionResult], list[dict[str, Any]]]:
    """Run a :class:`Study` (see :func:`run_study`); (its jobs, results, failures).

    Raises:
        StudyError: As :func:`run_study`, and a cell or game the study does not have.
    """
    from cocreate_ma import games
    from cocreate_ma.studies.files import StudyFileError

    options = options or RunOptions()
    try:
        jobs = plan_jobs(study, options, str(out) if out is not None else None)
    except StudyFileError as exc:
        raise StudyError(str(exc)) from exc
    try:
        check_seats(study, options.plugin_path)
        if jobs:
            register_detectors(jobs[0])  # every job names the same plugins
        check_games(study, games.names())
    except (StudyFileError, games.DetectorError) as exc:
        raise StudyError(str(exc)) from exc
    results, failures = run_study(
        jobs,
        f"study {study.id}",
        _plain(options),
        out=out,
        resume=resume,
        workers=workers,
        scheduler=scheduler,
        quiet=quiet,
        definition=study.as_dict(),
    )
    return jobs, results, failures


def _plain(options: RunOptions) -> dict[str, Any]:
    import dataclasses
    import json

    plain: dict[str, Any] = json.loads(json.dumps(dataclasses.asdict(options), default=str))
    return plain

"""Many sessions: a study as data, its one runner, its results and its table.

Owns a study's definition (:mod:`.definition`, read from TOML by
:mod:`.files`; the bundled ones in ``bundled/``), its sessions
(:mod:`.plan` turns a study into :class:`Job` s, :mod:`.job` runs one into
a typed :class:`SessionResult`, :mod:`.pool` runs many on a process pool or
Dask), the one runner with results.jsonl, resume and progress
(:mod:`.runner`, :mod:`.results`, :mod:`.progress`), and what the results
say: the table of named measures (:mod:`.table`), the tests across cells
(:mod:`.analyses`) and their statistics (:mod:`.stats`). May import
:mod:`cocreate_ma.analysis` and below.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from cocreate_ma.studies.definition import Analysis, Cell, Study
from cocreate_ma.studies.files import StudyFileError, available, find, load
from cocreate_ma.studies.job import Job, run_job
from cocreate_ma.studies.plan import RunOptions, jobs
from cocreate_ma.studies.pool import run_jobs
from cocreate_ma.studies.result import GameOutcome, SessionFailure, SessionResult

if TYPE_CHECKING:
    from cocreate_ma.studies.runner import StudyError, run, run_study

__all__ = [
    "Analysis",
    "Cell",
    "GameOutcome",
    "Job",
    "RunOptions",
    "SessionFailure",
    "SessionResult",
    "Study",
    "StudyError",
    "StudyFileError",
    "available",
    "find",
    "jobs",
    "load",
    "run",
    "run_job",
    "run_jobs",
    "run_study",
]

_RUNNER = ("StudyError", "run", "run_study")


def __getattr__(name: str) -> Any:
    # The runner imports the session, and through it the physics engine: only
    # on use, so that reading and checking a study file stays light.
    if name in _RUNNER:
        from cocreate_ma.studies import runner

        return getattr(runner, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")

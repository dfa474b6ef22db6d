"""A study's results on disk: one JSON line per finished session, written as it finishes.

A study directory holds::

    study.json      what the study is: its definition, its options, every job's key
    results.jsonl   one line per finished session, appended and flushed at once

Each line is ``{"index": i, "key": K, "result": {...}}`` for a session that
ran, or ``{"index": i, "key": K, "error": "...", "traceback": "..."}`` for one
that failed. ``K`` is the job's fields as canonical JSON (:func:`job_key`), so
a resumed study matches what it finds to what it would run, and a line cut
short by a kill is skipped when read. A resumed study runs the jobs without
a result line (failed ones again), and its results, read in job order, are
those of an uninterrupted run: each job is a pure function of its fields.
"""

from __future__ import annotations

import dataclasses
import json
import os
from collections.abc import Iterator, Mapping, Sequence
from pathlib import Path
from typing import Any

from cocreate_ma.studies.job import Job
from cocreate_ma.studies.result import SessionFailure, SessionResult

RESULTS_FILE = "results.jsonl"
STUDY_FILE = "study.json"


class StudyDirError(Exception):
    """The output directory cannot hold this study (unwritable, or holds another)."""


def job_key(job: Job) -> str:
    """The job's defining fields as canonical JSON (where it writes is not one)."""
    fields = dataclasses.asdict(job)
    fields.pop("out_dir", None)
    fields.pop("decisions", None)
    # A job without plugins or a world of its own keeps the key it had before them.
    for name in ("detectors", "plugin_path", "world"):
        if not fields[name]:
            del fields[name]
    return json.dumps(fields, sort_keys=True, separators=(",", ":"))


class ResultsFile:
    """The study directory of one study, opened for appending.

    Args:
        directory: The study directory (created if missing).
        jobs: Every job of the study, in order.
        study: What to record about the study in ``study.json`` (kind, options).
        resume: Continue the results already there (the study may have grown:
            more jobs than it was started with); without it a directory that
            already holds results is refused.

    Raises:
        StudyDirError: ``directory`` is not writable, holds results without
            ``resume``, or holds a study with a job this one does not have.
    """

    def __init__(
        self,
        directory: str | os.PathLike[str],
        jobs: Sequence[Job],
        study: Mapping[str, Any],
        *,
        resume: bool = False,
    ) -> None:
        self.directory = Path(directory)
        self.keys = [job_key(j) for j in jobs]
        self.path = self.directory / RESULTS_FILE
        check_writable(self.directory)
        spec_file = self.directory / STUDY_FILE
        spec = {**study, "jobs": self.keys}
        if self.path.exists() and self.path.stat().st_size > 0 and not resume:
            raise StudyDirError(
                f"{self.directory} already holds results ({RESULTS_FILE}); "
                "pass --resume to continue them, or choose another --out"
            )
        old = json.loads(spec_file.read_text()) if resume and spec_file.exists() else None
        # A study may grow (more seeds, another scenario): every job it had is still one.
        if old is not None and not set(old.get("jobs", [])) <= set(self.keys):
            raise StudyDirError(
                f"{self.directory} holds a different study ({old.get('kind', '?')} with "
                f"{len(old.get('jobs', []))} jobs); resume it with the options it was "
                "started with (or a superset of it), or choose another --out"
            )
        if old is None or old.get("jobs") != self.keys:
            tmp = spec_file.with_suffix(".tmp")
            tmp.write_text(json.dumps(spec, indent=1) + "\n")
            tmp.replace(spec_file)
        self._file = self.path.open("a", encoding="utf-8")
        if self.path.stat().st_size and not _ends_with_newline(self.path):
            self._file.write("\n")  # a line cut short by a kill stays apart from the next

    def records(self) -> Iterator[dict[str, Any]]:
        """Every complete line of the file whose key is one of this study's jobs."""
        if not self.path.exists():
            return
        index = {k: i for i, k in enumerate(self.keys)}
        with self.path.open(encoding="utf-8") as f:
            for line in f:
                try:
                    record = json.loads(line)
                except json.JSONDecodeError:
                    continue  # a line cut short by a kill
                if record.get("key") in index:
                    record["index"] = index[record["key"]]
                    yield record

    def done(self) -> dict[int, SessionResult]:
        """Job index -> result, for the jobs that finished without error."""
        return {
            r["index"]: SessionResult.from_dict(r["result"])
            for r in self.records()
            if "result" in r
        }

    def failed(self) -> dict[int, dict[str, Any]]:
        """Job index -> error record, for jobs whose latest line is an error."""
        latest: dict[int, dict[str, Any]] = {}
        for r in self.records():
            latest[r["index"]] = r
        return {i: r for i, r in latest.items() if "error" in r}

    def append(self, index: int, outcome: SessionResult | SessionFailure) -> None:
        """Write one finished session (a result, or a failure) and flush it."""
        record: dict[str, Any] = {"index": index, "key": self.keys[index]}
        if isinstance(outcome, SessionFailure):
            record |= {"error": outcome.error, "traceback": outcome.traceback}
        else:
            record["result"] = outcome.as_dict()
        self._file.write(json.dumps(record, allow_nan=True) + "\n")
        self._file.flush()
        os.fsync(self._file.fileno())

    def results(self) -> list[SessionResult]:
        """The finished results, in job order."""
        done = self.done()
        return [done[i] for i in sorted(done)]

    def close(self) -> None:
        """Close the file (everything appended is already on disk)."""
        self._file.close()


def _ends_with_newline(path: Path) -> bool:
    with path.open("rb") as f:
        f.seek(-1, os.SEEK_END)
        return f.read(1) == b"\n"


def check_writable(directory: str | os.PathLike[str]) -> None:
    """Create ``directory`` if needed and prove a file can be written in it.

    Raises:
        StudyDirError: It cannot.
    """
    directory = Path(directory)
    try:
        directory.mkdir(parents=True, exist_ok=True)
        probe = directory / ".write-test"
        probe.write_text("ok\n")
        probe.unlink()
    except OSError as exc:
        raise StudyDirError(f"--out {directory} is not writable: {exc.strerror or exc}") from exc


def load(directory: str | os.PathLike[str]) -> list[SessionResult]:
    """The finished results in a study directory, in job order (failed jobs left out).

    Raises:
        FileNotFoundError: No ``results.jsonl`` in ``directory``.
    """
    path = Path(directory) / RESULTS_FILE
    if not path.is_file():
        raise FileNotFoundError(f"no {RESULTS_FILE} in {directory}")
    spec_file = Path(directory) / STUDY_FILE
    # Job order is study.json's (a grown study renumbers); a line's own index otherwise.
    keys = json.loads(spec_file.read_text()).get("jobs", []) if spec_file.exists() else []
    order = {k: i for i, k in enumerate(keys)}
    done: dict[int, SessionResult] = {}
    with path.open(encoding="utf-8") as f:
        for line in f:
            try:
                record = json.loads(line)
            except json.JSONDecodeError:
                continue
            if "result" in record:
                key = order.get(record.get("key"), record["index"])
                done[key] = SessionResult.from_dict(record["result"])
    return [done[i] for i in sorted(done)]


def definition(directory: str | os.PathLike[str]) -> dict[str, Any]:
    """What ``study.json`` in a study directory says the study is ({} if it has none)."""
    spec_file = Path(directory) / STUDY_FILE
    if not spec_file.is_file():
        return {}
    data: dict[str, Any] = json.loads(spec_file.read_text())
    return data

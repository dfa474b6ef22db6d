"""Writing a trajectory while its session runs (the format: :mod:`cocreate_ma.record.trajectory`).

Rows are kept by column (:class:`~cocreate_ma.record.rows.RowBuffer`) until
they are written, then as Arrow tables: building a dict and growing fifty
lists per row, and a Parquet file per simulated second, cost more than the
physics of a fast session.
"""

from __future__ import annotations

import json
import math
import os
import shutil
import socket
import time
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq

from cocreate_ma.record.resume import recorded_parts, replayed
from cocreate_ma.record.rows import RowBuffer
from cocreate_ma.record.schema import EVENT_TYPE, schema, split_info, to_json
from cocreate_ma.record.trajectory import (
    DATA_FILE,
    FORMAT_VERSION,
    META_FILE,
    PARTS_DIR,
    Trajectory,
    TrajectoryError,
    has_trajectory,
    read_metadata,
    read_table,
    sidecar_json,
)
from cocreate_ma.world.events import Event
from cocreate_ma.world.state import WorldState

#: Rows per row group of the final file.
ROW_GROUP_ROWS = 20_000
#: Parquet options: dictionary encoding made writing twice as slow, and
#: the files no smaller (the float columns hardly repeat).
_PARQUET: dict[str, Any] = {"use_dictionary": False}
#: Values whose JSON text depends only on their type and value.
_SCALARS = (float, int, str, bool, type(None))
_EVENT_KEYS = tuple(EVENT_TYPE.names)
_NO_ACTIONS = [[math.nan] * 3] * 2  # the reset row's


def _same_json(a: Mapping[str, Any], b: Mapping[str, Any]) -> bool:
    """Whether two flat infos have the same JSON text (False when unsure)."""
    if a.keys() != b.keys():
        return False
    for key, x in a.items():
        y = b[key]
        kind = type(x)
        if kind is not type(y) or kind not in _SCALARS:
            return False
        if x is y:
            continue
        # -0.0 == 0.0 but their texts differ; NaN != NaN re-encodes.
        if x != y or (kind is float and math.copysign(1.0, x) != math.copysign(1.0, y)):
            return False
    return True


class TrajectoryWriter:
    """Writes rows as they come, keeping in memory a bounded number of them.

    Given a directory, rows waiting in memory become one more part file
    once ``flush_every`` of them wait and ``flush_wall_s`` wall seconds have
    passed since the last part (the first part does not wait), or whenever
    ``max_part_rows`` wait. A part is written under a temporary name beside
    the parts folder and renamed into it, so the folder only ever holds
    complete parts. A session in real time (a person at a pad) thus writes
    a part every ``flush_every`` rows; a fast one about one a second, and
    a killed process loses at most a second's work. The final file is
    written as the rows come, a row group per ``row_group_rows`` rows, so
    closing never reads the parts back; memory stays bounded by one row
    group. Without a directory every row is kept in memory.

    A directory that already holds a trajectory is refused unless
    ``overwrite`` (which deletes it) or ``resume``. Resuming checks that the
    recorded sidecar describes the same session, then compares each appended
    row with the recorded one until the recorded rows are used up, and only
    then writes again: the caller re-runs the session from its seed, and the
    record continues exactly where it stopped.

    Args:
        meta: The sidecar's content (must be JSON-serialisable).
        info_fields: Per seat, the numeric ``Decision.info`` keys to keep as columns.
        directory: Where to write; ``None`` keeps the trajectory in memory only.
        flush_every: Rows a part holds at least (the session passes one
            simulated second), unless the session closes or aborts first.
        overwrite: Replace a trajectory already in ``directory``.
        resume: Continue the interrupted trajectory in ``directory``.
        flush_wall_s: Wall seconds between parts, at least.
        max_part_rows: Rows a part holds at most.
        row_group_rows: Rows per row group of the final file (at least).

    Raises:
        FileExistsError: ``directory`` holds a trajectory and neither
            ``overwrite`` nor ``resume`` was given.
        TrajectoryError: Nothing to resume there, or it describes another session.
    """

    def __init__(
        self,
        meta: Mapping[str, Any],
        info_fields: Sequence[Sequence[str]] = ((), ()),
        directory: str | os.PathLike[str] | None = None,
        flush_every: int = 20,
        *,
        overwrite: bool = False,
        resume: bool = False,
        flush_wall_s: float = 1.0,
        max_part_rows: int = 6000,
        row_group_rows: int = ROW_GROUP_ROWS,
    ) -> None:
        self.meta = json.loads(to_json({**meta, "format": FORMAT_VERSION}))
        self.info_fields = (tuple(info_fields[0]), tuple(info_fields[1]))
        builtin = set(schema(((), ())).names)
        for s, keys in enumerate(self.info_fields):
            clash = [k for k in keys if f"seat{s}_{k}" in builtin]
            if clash or len(set(keys)) != len(keys):
                raise ValueError(
                    f"seat {s}'s player declares info_fields {list(keys)}: "
                    f"{clash or 'duplicates'} would overwrite the trajectory's own columns"
                )
        self.schema = schema(self.info_fields)
        self.directory = Path(directory) if directory is not None else None
        self.flush_every = max(1, int(flush_every))
        self.flush_wall_s = float(flush_wall_s)
        self.max_part_rows = max(self.flush_every, int(max_part_rows))
        self.row_group_rows = max(1, int(row_group_rows))
        self._rows_waiting = RowBuffer(self.schema)  # not yet in a part (or in memory)
        self._done: list[pa.Table] = []  # rows for the final file, not yet written to it
        self._done_rows = 0
        self._kept: list[pa.Table] = []  # every row so far: the trajectory close() returns
        self._final: pq.ParquetWriter | None = None
        self._last_part: float | None = None  # wall time of the last part
        self._json: list[tuple[dict[str, Any] | None, str]] = [(None, ""), (None, "")]
        self._rows = 0  # rows appended, including those checked against a record
        self._on_disk = 0
        self._parts = 0
        self._pending: list[Path] = []  # recorded parts not yet compared (resume)
        self._expected: list[dict[str, Any]] = []  # rows of the part being compared
        if self.directory is None:
            return
        self.directory.mkdir(parents=True, exist_ok=True)
        if resume:
            self._start_resume()
        else:
            if has_trajectory(self.directory):
                if not overwrite:
                    raise FileExistsError(
                        f"{self.directory} already holds a trajectory: replace it "
                        "(--force, overwrite=True) or continue it (--resume, resume=True)"
                    )
                shutil.rmtree(self.directory / PARTS_DIR, ignore_errors=True)
                (self.directory / DATA_FILE).unlink(missing_ok=True)
            (self.directory / PARTS_DIR).mkdir()
        self._write_meta({**self.meta, "status": "running", "run": _writer_run()})

    def _start_resume(self) -> None:
        assert self.directory is not None
        old, self._pending = recorded_parts(self.directory, self.meta)
        recorded = sum(read_metadata(p).num_rows for p in self._pending)
        self._on_disk = recorded
        self._parts = int(self._pending[-1].stem.split("-")[1]) + 1 if self._pending else 0
        self.meta["resumed"] = [*old.get("resumed", []), {"after_rows": recorded}]

    def __len__(self) -> int:
        return self._rows

    @property
    def replaying(self) -> bool:
        """Whether appended rows are still being compared with a record (resume)."""
        return bool(self._expected or self._pending)

    def recorded_row(self) -> dict[str, Any] | None:
        """The recorded row the next append will be compared with, or None."""
        if not self._expected and self._pending:
            part = read_table(self._pending.pop(0))
            self._keep(part)  # already on disk as a part; the final file needs it too
            self._expected = part.to_pylist()[::-1]
        return self._expected[-1] if self._expected else None

    def append(
        self,
        step: int,
        state: WorldState,
        actions: np.ndarray | None,
        infos: Sequence[Mapping[str, Any]],
        events: Sequence[Event],
    ) -> None:
        """Add the row of one control step (``actions`` None for the reset row).

        The row is built completely before it is kept, so a bad value (say
        an info that is not a mapping) raises without leaving a part row.

        Raises:
            TrajectoryError: Resuming, and the row differs from the recorded one.
        """
        floats, others = self._row(step, state, actions, infos, events)
        expected = self.recorded_row() if self._pending or self._expected else None
        if expected is not None:
            named = self._rows_waiting.named(floats, others)
            bad = [n for n in self.schema.names if not replayed(n, named, expected)]
            if bad:
                raise TrajectoryError(
                    f"{self.directory}: cannot resume: the replayed step {step} differs from "
                    f"the recorded one in {', '.join(bad[:4])}"
                )
            self._expected.pop()
            self._rows += 1
            return
        self._rows_waiting.add(floats, others)
        self._rows += 1
        waiting = len(self._rows_waiting)
        if self.directory is not None and waiting >= self.flush_every:
            due = self._last_part is None or (
                time.monotonic() - self._last_part >= self.flush_wall_s
            )
            if due or waiting >= self.max_part_rows:
                self.flush()

    def _info_json(self, seat: int, info: dict[str, Any]) -> str:
        # Players repeat their info between decisions: encode it once.
        last, text = self._json[seat]
        if last is None or not _same_json(info, last):
            text = to_json(info)
            self._json[seat] = (info, text)
        return text

    def _row(
        self,
        step: int,
        state: WorldState,
        actions: np.ndarray | None,
        infos: Sequence[Mapping[str, Any]],
        events: Sequence[Event],
    ) -> tuple[list[float], tuple[Any, ...]]:
        """The row's float64 values and its other values, each in schema order."""
        (p0, p1), (pv0, pv1) = state.posture.tolist(), state.posture_vel.tolist()
        (h0, h1), (hv0, hv1) = state.hand_pos_m.tolist(), state.hand_vel_m_s.tolist()
        a0, a1 = _NO_ACTIONS if actions is None else np.asarray(actions, float).tolist()
        text0, values0 = split_info(infos[0] or {}, self.info_fields[0])
        text1, values1 = split_info(infos[1] or {}, self.info_fields[1])
        floats = [
            state.t_s,
            *p0,
            *pv0,
            *h0,
            *hv0,
            *a0,
            *values0,
            *p1,
            *pv1,
            *h1,
            *hv1,
            *a1,
            *values1,
            *state.ball_pos_m.tolist(),
            *state.ball_vel_m_s.tolist(),
            float(state.ball_spin_rad_s),
        ]
        texts = (self._info_json(0, text0), self._info_json(1, text1))
        kept = [{k: getattr(e, k) for k in _EVENT_KEYS} for e in events] if events else []
        return floats, (step, *texts, int(state.holder), bool(state.ball_on_floor), kept)

    def table(self) -> pa.Table:
        """The rows not yet in a part file (all of them without a directory), as a table."""
        waiting = self._waiting_table()
        if self.directory is not None:
            return waiting
        return pa.concat_tables([*self._done, waiting])

    def _waiting_table(self) -> pa.Table:
        return self._rows_waiting.table()

    def _keep(self, table: pa.Table) -> None:
        """Keep rows for the final file; write a row group when one is full."""
        self._done.append(table)
        self._kept.append(table)
        self._done_rows += table.num_rows
        if self.directory is not None and self._done_rows >= self.row_group_rows:
            self._write_final()

    def _write_final(self) -> None:
        assert self.directory is not None
        if self._final is None:
            self._final = pq.ParquetWriter(
                self.directory / (DATA_FILE + ".tmp"), self.schema, **_PARQUET
            )
        if self._done:
            self._final.write_table(pa.concat_tables(self._done))
        self._done, self._done_rows = [], 0

    def flush(self) -> None:
        """Write the rows waiting in memory as one more part file."""
        if self.directory is None or not self._rows_waiting:
            return
        table = self._waiting_table()
        name = f"part-{self._parts:06d}.parquet"
        tmp = self.directory / f".{name}.tmp"  # beside the parts folder, never in it
        pq.write_table(table, tmp, **_PARQUET)
        tmp.replace(self.directory / PARTS_DIR / name)  # a part is complete or absent
        self._parts += 1
        self._on_disk += table.num_rows
        self._rows_waiting.clear()
        self._last_part = time.monotonic()
        self._keep(table)

    def close(self, **run_info: Any) -> Trajectory:
        """Finish: write the final file, complete the sidecar.

        Raises:
            TrajectoryError: Resuming, and fewer rows came than were recorded.
        """
        meta = {**self.meta, "run": json.loads(to_json(run_info))} if run_info else self.meta
        if self.directory is None:
            return Trajectory(meta, self.table())
        if self.replaying:
            raise TrajectoryError(f"{self.directory}: the session ended before its recorded rows")
        self._keep(self._waiting_table())  # straight into the final file: no part needed
        self._rows_waiting.clear()
        self._write_final()
        assert self._final is not None
        self._final.close()
        self._final = None
        data = self.directory / DATA_FILE
        (self.directory / (DATA_FILE + ".tmp")).replace(data)
        self._write_meta({**meta, "status": "complete", "rows": self._rows})
        shutil.rmtree(self.directory / PARTS_DIR, ignore_errors=True)
        # The rows written, from memory: reading the file back costs several
        # times what writing it did.
        table = pa.concat_tables(self._kept) if self._kept else self.schema.empty_table()
        return Trajectory(meta | {"status": "complete", "rows": self._rows}, table)

    def abort(self, reason: str, status: str = "aborted") -> None:
        """Keep what was recorded after a failure; mark the sidecar.

        Args:
            reason: What happened, for the sidecar.
            status: ``"aborted"`` (an error) or ``"interrupted"`` (a signal).
        """
        if self.directory is None:
            return
        try:
            if self._final is not None:  # the parts hold every row: drop the half file
                self._final.close()
                self._final = None
                (self.directory / (DATA_FILE + ".tmp")).unlink(missing_ok=True)
            self.flush()
        finally:  # the sidecar says what happened even if the flush failed
            meta = {**self.meta, "status": status, "reason": reason, "rows": self._on_disk}
            self._write_meta(meta)

    def _write_meta(self, meta: Mapping[str, Any]) -> None:
        assert self.directory is not None
        tmp = self.directory / (META_FILE + ".tmp")
        tmp.write_text(sidecar_json(meta) + "\n")
        tmp.replace(self.directory / META_FILE)


def _writer_run() -> dict[str, Any]:
    return {"pid": os.getpid(), "host": socket.gethostname()}

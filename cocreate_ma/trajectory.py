"""The record of a session and its file format.

A trajectory is one row per control step (row 0 is the state right after
``reset``) with both seats' postures, hand positions and velocities, their
actions, the ball's state, the holder, the step's events, and each player's
``Decision.info``. On disk it is a directory::

    trajectory.parquet   the rows (pyarrow; pandas reads it directly)
    trajectory.json      sidecar: scenario, seed, package versions, parameters

While a session runs, rows go to ``trajectory.parts/part-NNNNNN.parquet``,
one complete Parquet file per flush (at least once per simulated second),
each written beside the folder and renamed into it, so a session killed
half-way leaves only complete parts (``pandas.read_parquet`` reads the
folder); :meth:`Trajectory.load` reads them when the final file is missing.
Rows on disk are dropped from memory. Closing the writer compacts the parts
into ``trajectory.parquet``.

The sidecar is strict JSON (non-finite numbers are written as the strings
``"nan"``, ``"inf"``, ``"-inf"``). Its ``status`` is ``running`` (with the
writer's ``run.pid`` and ``run.host``), ``complete``, ``aborted`` (an error,
with its ``reason``) or ``interrupted`` (a signal; also how a ``running``
sidecar whose process is gone is read). A resumed session lists where it
was resumed under ``resumed``.

Columns (``s`` = 0, 1): ``step``, ``t_s``; ``seat{s}_reach``,
``seat{s}_height``, ``seat{s}_grasp``, ``seat{s}_reach_vel``,
``seat{s}_height_vel`` (ego-centric posture and rates); ``seat{s}_x_m``,
``seat{s}_z_m``, ``seat{s}_vx_m_s``, ``seat{s}_vz_m_s`` (hand, world frame);
``seat{s}_action_reach`` / ``_height`` / ``_grasp`` (NaN in row 0);
``seat{s}_info`` (the whole ``Decision.info`` as JSON) and ``seat{s}_<key>``
for each numeric key the player declares in ``info_fields``; ``ball_x_m``,
``ball_z_m``, ``ball_vx_m_s``, ``ball_vz_m_s``, ``ball_spin_rad_s``,
``holder`` (-1: nobody), ``ball_on_floor``; ``events`` (a list of structs
with the fields of :class:`~cocreate_ma.events.Event`).
"""

from __future__ import annotations

import json
import math
import os
import shutil
import socket
from collections.abc import Iterator, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq

from cocreate_ma.events import Event
from cocreate_ma.state import WorldState

DATA_FILE = "trajectory.parquet"
META_FILE = "trajectory.json"
PARTS_DIR = "trajectory.parts"

_POSTURE = ("reach", "height", "grasp")
EVENT_TYPE = pa.struct(
    [
        ("t_s", pa.float64()),
        ("kind", pa.string()),
        ("subject", pa.string()),
        ("seat", pa.int8()),
        ("x_m", pa.float64()),
        ("z_m", pa.float64()),
        ("vx_m_s", pa.float64()),
        ("vz_m_s", pa.float64()),
    ]
)


def _json_default(value: Any) -> Any:
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, tuple | set | frozenset):
        return list(value)
    return repr(value)


def to_json(value: Any) -> str:
    """JSON text of ``value``; numpy values become plain numbers and lists."""
    return json.dumps(value, default=_json_default, sort_keys=True, allow_nan=True)


def schema(info_fields: Sequence[Sequence[str]]) -> pa.Schema:
    """The Parquet schema for players that declare ``info_fields`` (one per seat)."""
    fields: list[tuple[str, pa.DataType]] = [("step", pa.int32()), ("t_s", pa.float64())]
    for s in (0, 1):
        p = f"seat{s}_"
        fields += [(p + n, pa.float64()) for n in _POSTURE]
        fields += [(p + "reach_vel", pa.float64()), (p + "height_vel", pa.float64())]
        fields += [(p + n, pa.float64()) for n in ("x_m", "z_m", "vx_m_s", "vz_m_s")]
        fields += [(p + "action_" + n, pa.float64()) for n in _POSTURE]
        fields += [(p + "info", pa.string())]
        fields += [(p + key, pa.float64()) for key in info_fields[s]]
    fields += [(n, pa.float64()) for n in ("ball_x_m", "ball_z_m", "ball_vx_m_s", "ball_vz_m_s")]
    fields += [("ball_spin_rad_s", pa.float64()), ("holder", pa.int8())]
    fields += [("ball_on_floor", pa.bool_()), ("events", pa.list_(EVENT_TYPE))]
    return pa.schema(fields)


def _number(value: Any) -> float:
    try:
        return float(value)
    except (TypeError, ValueError):
        return math.nan


def tables_equal(a: pa.Table, b: pa.Table) -> bool:
    """Exact equality of two tables, with NaN equal to NaN (Arrow's is not)."""
    if a.schema != b.schema or a.num_rows != b.num_rows:
        return False
    for name in a.column_names:
        x, y = a.column(name), b.column(name)
        if pa.types.is_floating(x.type):
            xs = x.to_numpy(zero_copy_only=False)
            if not np.array_equal(xs, y.to_numpy(zero_copy_only=False), equal_nan=True):
                return False
        elif not x.equals(y):
            return False
    return True


class TrajectoryError(ValueError):
    """A trajectory on disk that cannot be read, resumed or written (one line)."""


#: Sidecar keys that say how a run went, not what was run: ignored when a
#: resumed session's parameters are compared with the recorded ones.
RUN_KEYS = ("run", "status", "rows", "reason", "resumed", "versions")


def strict_value(value: Any) -> Any:
    """Plain JSON data with non-finite floats as strings, so it is standard JSON."""
    if isinstance(value, float) and not math.isfinite(value):
        return repr(value)  # 'nan', 'inf', '-inf'
    if isinstance(value, dict):
        return {k: strict_value(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [strict_value(v) for v in value]
    return value


def sidecar_json(meta: Mapping[str, Any]) -> str:
    """The sidecar's text: strict JSON (NaN and infinities written as strings)."""
    plain = strict_value(json.loads(to_json(dict(meta))))
    return json.dumps(plain, sort_keys=True, allow_nan=False)


def _writer_alive(meta: Mapping[str, Any]) -> bool:
    """Whether the process that wrote a ``running`` sidecar may still be writing."""
    run = meta.get("run") or {}
    pid, host = run.get("pid"), run.get("host")
    if not isinstance(pid, int) or host != socket.gethostname():
        return host is not None and host != socket.gethostname()  # elsewhere: unknown
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # alive, another user's
        return True
    return True


def has_trajectory(directory: str | os.PathLike[str]) -> bool:
    """Whether ``directory`` holds a trajectory (complete or partial)."""
    d = Path(directory)
    return any((d / name).exists() for name in (DATA_FILE, META_FILE, PARTS_DIR))


def _same(a: Any, b: Any) -> bool:
    """Equality of row values with NaN equal to NaN."""
    if isinstance(a, float) and isinstance(b, float):
        return a == b or (math.isnan(a) and math.isnan(b))
    if isinstance(a, list) and isinstance(b, list):
        return len(a) == len(b) and all(_same(x, y) for x, y in zip(a, b, strict=True))
    if isinstance(a, dict) and isinstance(b, dict):
        return a.keys() == b.keys() and all(_same(a[k], b[k]) for k in a)
    return bool(a == b)


class TrajectoryWriter:
    """Writes rows as they come, keeping in memory only those not yet on disk.

    Given a directory, every ``flush_every`` rows become one more part file,
    written under a temporary name beside the parts folder and renamed into
    it, so the folder only ever holds complete parts. Rows written are
    dropped from memory, so a session of any length needs the same memory.
    Without a directory every row is kept in memory.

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
        flush_every: Rows per part file (the session passes one simulated second).
        overwrite: Replace a trajectory already in ``directory``.
        resume: Continue the interrupted trajectory in ``directory``.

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
    ) -> None:
        self.meta = json.loads(to_json(dict(meta)))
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
        self._buffer: dict[str, list[Any]] = {name: [] for name in self.schema.names}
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
        d = self.directory
        if (d / DATA_FILE).exists():
            raise TrajectoryError(f"{d}: the session is complete; there is nothing to resume")
        if not (d / META_FILE).exists() or not (d / PARTS_DIR).is_dir():
            raise TrajectoryError(f"{d}: no interrupted trajectory to resume")
        old = _read_meta(d / META_FILE)
        if old.get("status") == "running" and _writer_alive(old):
            raise TrajectoryError(f"{d}: still being written by {old['run']}")
        mine = json.loads(sidecar_json(self.meta))
        differ = sorted(k for k in {*old, *mine} if k not in RUN_KEYS and old.get(k) != mine.get(k))
        if differ:
            raise TrajectoryError(
                f"{d}: recorded with other {', '.join(differ)}; resume with the same "
                "scenario, seed and duration"
            )
        self._pending = sorted((d / PARTS_DIR).glob("part-*.parquet"))
        for stray in (d / PARTS_DIR).iterdir():
            if stray not in self._pending:  # left by an older version mid-write
                stray.unlink()
        recorded = sum(_read_metadata(p).num_rows for p in self._pending)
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
            part = self._pending.pop(0)
            self._expected = _read_table(part).to_pylist()[::-1]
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

        The row is built completely before any column grows, so a bad value
        (say an info that is not a mapping) raises without leaving the
        columns of unequal length.

        Raises:
            TrajectoryError: Resuming, and the row differs from the recorded one.
        """
        row = self._row(step, state, actions, infos, events)
        expected = self.recorded_row()
        if expected is not None:
            bad = [n for n in self.schema.names if not _same(row[n], expected.get(n))]
            if bad:
                raise TrajectoryError(
                    f"{self.directory}: cannot resume: the replayed step {step} differs from "
                    f"the recorded one in {', '.join(bad[:4])}"
                )
            self._expected.pop()
            self._rows += 1
            return
        for name, column in self._buffer.items():
            column.append(row[name])
        self._rows += 1
        if self.directory is not None and len(self._buffer["step"]) >= self.flush_every:
            self.flush()

    def _row(
        self,
        step: int,
        state: WorldState,
        actions: np.ndarray | None,
        infos: Sequence[Mapping[str, Any]],
        events: Sequence[Event],
    ) -> dict[str, Any]:
        row: dict[str, Any] = {"step": step, "t_s": state.t_s}
        for s in (0, 1):
            p = f"seat{s}_"
            info = dict(infos[s] or {})
            for i, name in enumerate(_POSTURE):
                row[p + name] = float(state.posture[s, i])
                row[p + "action_" + name] = math.nan if actions is None else float(actions[s][i])
            row[p + "reach_vel"] = float(state.posture_vel[s, 0])
            row[p + "height_vel"] = float(state.posture_vel[s, 1])
            row[p + "x_m"] = float(state.hand_pos_m[s, 0])
            row[p + "z_m"] = float(state.hand_pos_m[s, 1])
            row[p + "vx_m_s"] = float(state.hand_vel_m_s[s, 0])
            row[p + "vz_m_s"] = float(state.hand_vel_m_s[s, 1])
            row[p + "info"] = to_json(info)
            for key in self.info_fields[s]:
                row[p + key] = _number(info.get(key))
        row["ball_x_m"] = float(state.ball_pos_m[0])
        row["ball_z_m"] = float(state.ball_pos_m[1])
        row["ball_vx_m_s"] = float(state.ball_vel_m_s[0])
        row["ball_vz_m_s"] = float(state.ball_vel_m_s[1])
        row["ball_spin_rad_s"] = float(state.ball_spin_rad_s)
        row["holder"] = int(state.holder)
        row["ball_on_floor"] = bool(state.ball_on_floor)
        row["events"] = [{k: getattr(e, k) for k in EVENT_TYPE.names} for e in events]
        return row

    def table(self) -> pa.Table:
        """The rows held in memory (all of them without a directory) as an Arrow table."""
        return pa.table(self._buffer, schema=self.schema)

    def flush(self) -> None:
        """Write the rows held in memory as one more part file, and drop them."""
        if self.directory is None or not self._buffer["step"]:
            return
        name = f"part-{self._parts:06d}.parquet"
        tmp = self.directory / f".{name}.tmp"  # beside the parts folder, never in it
        pq.write_table(self.table(), tmp)
        tmp.replace(self.directory / PARTS_DIR / name)  # a part is complete or absent
        self._parts += 1
        self._on_disk += len(self._buffer["step"])
        for column in self._buffer.values():
            column.clear()

    def close(self, **run_info: Any) -> Trajectory:
        """Finish: compact the parts into one file, complete the sidecar.

        Raises:
            TrajectoryError: Resuming, and fewer rows came than were recorded.
        """
        meta = {**self.meta, "run": json.loads(to_json(run_info))} if run_info else self.meta
        if self.directory is None:
            return Trajectory(meta, self.table())
        if self.replaying:
            raise TrajectoryError(f"{self.directory}: the session ended before its recorded rows")
        self.flush()
        data = self.directory / DATA_FILE
        tmp = self.directory / (DATA_FILE + ".tmp")
        parts = sorted((self.directory / PARTS_DIR).glob("part-*.parquet"))
        with pq.ParquetWriter(tmp, self.schema) as out:
            batch: list[pa.Table] = []
            for part in parts:  # a few parts at a time: memory stays bounded
                batch.append(_read_table(part))
                if sum(t.num_rows for t in batch) >= ROW_GROUP_ROWS:
                    out.write_table(pa.concat_tables(batch))
                    batch = []
            if batch or not parts:
                out.write_table(pa.concat_tables(batch) if batch else self.table())
        tmp.replace(data)
        self._write_meta({**meta, "status": "complete", "rows": self._rows})
        shutil.rmtree(self.directory / PARTS_DIR, ignore_errors=True)
        return Trajectory(meta | {"status": "complete", "rows": self._rows}, _read_table(data))

    def abort(self, reason: str, status: str = "aborted") -> None:
        """Keep what was recorded after a failure; mark the sidecar.

        Args:
            reason: What happened, for the sidecar.
            status: ``"aborted"`` (an error) or ``"interrupted"`` (a signal).
        """
        if self.directory is None:
            return
        try:
            self.flush()
        finally:  # the sidecar says what happened even if the flush failed
            meta = {**self.meta, "status": status, "reason": reason, "rows": self._on_disk}
            self._write_meta(meta)

    def _write_meta(self, meta: Mapping[str, Any]) -> None:
        assert self.directory is not None
        tmp = self.directory / (META_FILE + ".tmp")
        tmp.write_text(sidecar_json(meta) + "\n")
        tmp.replace(self.directory / META_FILE)


ROW_GROUP_ROWS = 20_000


def _writer_run() -> dict[str, Any]:
    return {"pid": os.getpid(), "host": socket.gethostname()}


def _one_line(exc: BaseException) -> str:
    text = str(exc).strip().splitlines()
    return f"{type(exc).__name__}: {text[0] if text else ''}"


def _read_table(path: Path) -> pa.Table:
    try:
        return pq.read_table(path)
    except (pa.ArrowException, OSError) as exc:
        raise TrajectoryError(f"{path}: not a readable Parquet file ({_one_line(exc)})") from exc


def _read_metadata(path: Path) -> Any:
    try:
        return pq.read_metadata(path)
    except (pa.ArrowException, OSError) as exc:
        raise TrajectoryError(f"{path}: not a readable Parquet file ({_one_line(exc)})") from exc


def _read_meta(path: Path) -> dict[str, Any]:
    try:
        meta = json.loads(path.read_text(encoding="utf-8"))
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise TrajectoryError(f"{path}: not a JSON sidecar ({_one_line(exc)})") from exc
    if not isinstance(meta, dict):
        raise TrajectoryError(f"{path}: not a JSON sidecar (a {type(meta).__name__})")
    if meta.get("status") == "running" and not _writer_alive(meta):
        # Killed without a chance to say so (SIGKILL, power loss).
        meta["status"] = "interrupted"
        meta.setdefault("reason", "the writing process ended without closing the record")
    return meta


class Trajectory:
    """A recorded session: the sidecar metadata and the table of rows.

    Args:
        meta: Scenario, seed, versions, parameters (and ``run`` timing).
        table: One row per control step (see the module docstring).
    """

    def __init__(self, meta: Mapping[str, Any], table: pa.Table) -> None:
        self.meta = dict(meta)
        self.table = table

    def __len__(self) -> int:
        return int(self.table.num_rows)

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Trajectory):
            return NotImplemented
        # How a run went (timing, an interruption and its resumption) is not
        # what was run.
        skip = ("run", "status", "rows", "reason", "resumed")
        mine = {k: v for k, v in self.meta.items() if k not in skip}
        theirs = {k: v for k, v in other.meta.items() if k not in skip}
        return mine == theirs and tables_equal(self.table, other.table)

    __hash__ = None  # type: ignore[assignment]

    @classmethod
    def load(cls, path: str | os.PathLike[str]) -> Trajectory:
        """Read a trajectory directory (or its ``trajectory.parquet``).

        A directory without the final file (a session that was killed) is
        read from its part files: everything up to the last flush. A sidecar
        still saying ``running`` whose writing process is gone (on this host)
        is read as ``interrupted``.

        Raises:
            FileNotFoundError: Nothing readable at ``path``.
            TrajectoryError: A file there is damaged (e.g. truncated).
        """
        path = Path(path)
        if path.suffix == ".parquet":
            if not path.is_file():
                raise FileNotFoundError(f"no trajectory at {path}")
            # Only a file named trajectory.parquet has the sidecar beside it.
            meta_file = path.parent / META_FILE
            has_meta = path.name == DATA_FILE and meta_file.exists()
            return cls(_read_meta(meta_file) if has_meta else {}, _read_table(path))
        directory = path
        meta_file = directory / META_FILE
        meta = _read_meta(meta_file) if meta_file.exists() else {}
        data = directory / DATA_FILE
        if data.exists():
            return cls(meta, _read_table(data))
        parts = sorted((directory / PARTS_DIR).glob("part-*.parquet"))
        if not parts:
            raise FileNotFoundError(f"no trajectory at {path}: neither {DATA_FILE} nor parts")
        return cls(meta, pa.concat_tables([_read_table(p) for p in parts]))

    def save(self, directory: str | os.PathLike[str]) -> Path:
        """Write this trajectory to ``directory``; return the directory."""
        directory = Path(directory)
        directory.mkdir(parents=True, exist_ok=True)
        pq.write_table(self.table, directory / DATA_FILE)
        (directory / META_FILE).write_text(sidecar_json(self.meta) + "\n")
        return directory

    def to_pandas(self) -> Any:
        """The rows as a pandas DataFrame."""
        return self.table.to_pandas()

    def column(self, name: str) -> np.ndarray:
        """One column as a numpy array."""
        return np.asarray(self.table.column(name).to_numpy(zero_copy_only=False))

    @property
    def events(self) -> list[Event]:
        """Every event of the session, in time order."""
        out: list[Event] = []
        for row in self.table.column("events").to_pylist():
            out.extend(Event(**e) for e in row)
        return out

    def event_table(self, *, arrow: bool = False) -> Any:
        """Every event as one flat table: one row per event, in time order.

        Columns: ``step`` (the trajectory row it belongs to), ``t_s``,
        ``seat`` (0 or 1; missing for ball events that involve no seat),
        ``kind``, ``subject``, ``x_m``, ``z_m``, ``vx_m_s``, ``vz_m_s`` (the
        fields of :class:`~cocreate_ma.events.Event`). ``seat`` stays an
        integer: pandas' nullable ``Int8`` (missing is ``<NA>``), never a float.

        Args:
            arrow: Return a pyarrow Table instead (``seat`` int8 with nulls),
                which ``polars.from_arrow`` reads without a copy.

        Returns:
            A pandas DataFrame (or, with ``arrow``, a pyarrow Table).
        """
        import pyarrow.compute as pc

        events = self.table.column("events").combine_chunks()
        flat = pc.list_flatten(events)
        columns = {"step": pc.take(self.table.column("step"), pc.list_parent_indices(events))}
        columns.update({field.name: flat.field(field.name) for field in EVENT_TYPE})
        order = ["step", "t_s", "seat", "kind", "subject", "x_m", "z_m", "vx_m_s", "vz_m_s"]
        table = pa.table({name: columns[name] for name in order})
        if arrow:
            return table
        import pandas as pd

        return table.to_pandas(types_mapper={pa.int8(): pd.Int8Dtype()}.get)

    def infos(self, seat: int) -> list[dict[str, Any]]:
        """The ``Decision.info`` of one seat, per row (row 0 is empty)."""
        return [json.loads(text) for text in self.table.column(f"seat{seat}_info").to_pylist()]

    def states(self) -> Iterator[WorldState]:
        """The physical state of each row (for offline event detection)."""
        d = self.table.to_pydict()
        for i in range(len(self)):
            yield WorldState(
                t_s=d["t_s"][i],
                hand_pos_m=np.array([[d[f"seat{s}_x_m"][i], d[f"seat{s}_z_m"][i]] for s in (0, 1)]),
                hand_vel_m_s=np.array(
                    [[d[f"seat{s}_vx_m_s"][i], d[f"seat{s}_vz_m_s"][i]] for s in (0, 1)]
                ),
                posture=np.array([[d[f"seat{s}_{n}"][i] for n in _POSTURE] for s in (0, 1)]),
                posture_vel=np.array(
                    [[d[f"seat{s}_reach_vel"][i], d[f"seat{s}_height_vel"][i]] for s in (0, 1)]
                ),
                ball_pos_m=np.array([d["ball_x_m"][i], d["ball_z_m"][i]]),
                ball_vel_m_s=np.array([d["ball_vx_m_s"][i], d["ball_vz_m_s"][i]]),
                ball_spin_rad_s=d["ball_spin_rad_s"][i],
                holder=d["holder"][i],
                ball_on_floor=d["ball_on_floor"][i],
            )

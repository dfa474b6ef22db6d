"""The record of a session and its file format.

A trajectory is one row per control step (row 0 is the state right after
``reset``) with both seats' postures, hand positions and velocities, their
actions, the ball's state, the holder, the step's events, and each player's
``Decision.info``. On disk it is a directory::

    trajectory.parquet   the rows (pyarrow; pandas reads it directly)
    trajectory.json      sidecar: scenario, seed, package versions, parameters

While a session runs, rows go to ``trajectory.parts/part-NNNNNN.parquet``,
one complete Parquet file per flush (the first after one simulated second,
then about once per wall second and at least once per simulated second of
a session in real time; :class:`~cocreate_ma.record.writer.TrajectoryWriter`),
each written beside the folder and renamed into it, so a session killed
half-way leaves only complete parts (``pandas.read_parquet`` reads the
folder); :meth:`Trajectory.load` reads them when the final file is missing.
``trajectory.parquet`` is written as the session goes (as
``trajectory.parquet.tmp`` until the session ends, when the parts are
removed).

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
``seat{s}_<key>`` for each numeric key the player declares in
``info_fields`` (its value as a float, NaN where it is not a number) and
``seat{s}_info``, the rest of ``Decision.info`` as JSON: a declared key
whose value is a finite ``float`` is in its column only (an info repeats
from step to step, and encoding it again every step cost most of writing a
row); :meth:`Trajectory.infos` and :func:`~cocreate_ma.record.schema.info_of`
put the two together. ``ball_x_m``, ``ball_z_m``, ``ball_vx_m_s``,
``ball_vz_m_s``, ``ball_spin_rad_s``, ``holder`` (-1: nobody),
``ball_on_floor``; ``events`` (a list of structs with the fields of
:class:`~cocreate_ma.world.events.Event`). The Arrow schema and the encoding
of the values are :mod:`cocreate_ma.record.schema`'s.
"""

from __future__ import annotations

import json
import math
import os
import socket
from collections.abc import Iterator, Mapping
from pathlib import Path
from typing import Any

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq

from cocreate_ma.record.schema import EVENT_TYPE, POSTURE, info_of, schema, to_json
from cocreate_ma.world.events import Event
from cocreate_ma.world.state import WorldState

DATA_FILE = "trajectory.parquet"
META_FILE = "trajectory.json"
PARTS_DIR = "trajectory.parts"

#: The columns of every trajectory (the rest are players' info fields).
_BUILTIN = frozenset(schema(((), ())).names)


def row_info(row: Mapping[str, Any], seat: int) -> dict[str, Any]:
    """One seat's ``Decision.info`` from a row (column name -> value) of the table."""
    p = f"seat{seat}_"
    columns = {k[len(p) :]: v for k, v in row.items() if k.startswith(p) and k not in _BUILTIN}
    return info_of(row[p + "info"], columns)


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
#: resumed session's parameters are compared with the recorded ones (the
#: format and the package version are checked on their own).
RUN_KEYS = ("run", "status", "rows", "reason", "resumed", "versions", "format")
#: The layout of a record (columns, sidecar keys) this package writes and reads;
#: it rises when a reader of the old layout would misread the new one. A
#: sidecar without it is format 1.
FORMAT_VERSION = 1


def check_format(meta: Mapping[str, Any], where: Path) -> None:
    """Refuse a record written in a newer format than this package reads (one line)."""
    found = meta.get("format", 1)
    if not isinstance(found, int) or found > FORMAT_VERSION:
        made_by = (meta.get("versions") or {}).get("cocreate_ma", "?")
        raise TrajectoryError(
            f"{where}: a record of format {found!r} (cocreate_ma {made_by}); this "
            f"cocreate_ma reads format {FORMAT_VERSION} and older: upgrade it"
        )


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


def writer_alive(meta: Mapping[str, Any]) -> bool:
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


def _one_line(exc: BaseException) -> str:
    text = str(exc).strip().splitlines()
    return f"{type(exc).__name__}: {text[0] if text else ''}"


def read_table(path: Path) -> pa.Table:
    """A Parquet file as a table; a damaged file is a one-line TrajectoryError."""
    try:
        # Not pq.read_table: its dataset path imports pandas (half a second).
        with pq.ParquetFile(path) as file:
            return file.read()
    except (pa.ArrowException, OSError) as exc:
        raise TrajectoryError(f"{path}: not a readable Parquet file ({_one_line(exc)})") from exc


#: Columns every trajectory has: a Parquet file without them is some other table.
CORE_COLUMNS = ("step", "t_s", "ball_x_m", "seat0_reach", "seat1_reach")


def _trajectory_table(path: Path) -> pa.Table:
    """:func:`read_table`, refusing a Parquet file that is no trajectory in one line."""
    table = read_table(path)
    missing = [c for c in CORE_COLUMNS if c not in table.column_names]
    if missing:
        what = " (a run's per-decision snapshots)" if path.name == "decisions.parquet" else ""
        raise TrajectoryError(
            f"{path}: not a trajectory{what}, it has no column {missing[0]!r}; "
            f"give a run directory or its {DATA_FILE}"
        )
    return table


def read_metadata(path: Path) -> Any:
    """A Parquet file's metadata; a damaged file is a one-line TrajectoryError."""
    try:
        return pq.read_metadata(path)
    except (pa.ArrowException, OSError) as exc:
        raise TrajectoryError(f"{path}: not a readable Parquet file ({_one_line(exc)})") from exc


def read_meta(path: Path) -> dict[str, Any]:
    """A sidecar (a stale ``running`` one read as ``interrupted``); TrajectoryError if damaged."""
    try:
        meta = json.loads(path.read_text(encoding="utf-8"))
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise TrajectoryError(f"{path}: not a JSON sidecar ({_one_line(exc)})") from exc
    if not isinstance(meta, dict):
        raise TrajectoryError(f"{path}: not a JSON sidecar (a {type(meta).__name__})")
    if meta.get("status") == "running" and not writer_alive(meta):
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
        # Every detector reads the events; parsing them once per table saves a
        # sixth of a detection pass. Keyed by the table, which arrow never mutates.
        self._events: tuple[pa.Table, tuple[Event, ...]] | None = None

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
            meta = read_meta(meta_file) if has_meta else {}
            check_format(meta, meta_file)
            return cls(meta, _trajectory_table(path))
        directory = path
        meta_file = directory / META_FILE
        meta = read_meta(meta_file) if meta_file.exists() else {}
        check_format(meta, meta_file)
        data = directory / DATA_FILE
        if data.exists():
            return cls(meta, _trajectory_table(data))
        parts = sorted((directory / PARTS_DIR).glob("part-*.parquet"))
        if not parts:
            raise FileNotFoundError(f"no trajectory at {path}: neither {DATA_FILE} nor parts")
        return cls(meta, pa.concat_tables([read_table(p) for p in parts]))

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
        """Every event of the session, in time order (a new list each time)."""
        if self._events is None or self._events[0] is not self.table:
            parsed = tuple(
                Event(**e) for row in self.table.column("events").to_pylist() for e in row
            )
            self._events = (self.table, parsed)
        return list(self._events[1])

    def event_table(self, *, arrow: bool = False) -> Any:
        """Every event as one flat table: one row per event, in time order.

        Columns: ``step`` (the trajectory row it belongs to), ``t_s``,
        ``seat`` (0 or 1; missing for ball events that involve no seat),
        ``kind``, ``subject``, ``x_m``, ``z_m``, ``vx_m_s``, ``vz_m_s`` (the
        fields of :class:`~cocreate_ma.world.events.Event`). ``seat`` stays an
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
        """The ``Decision.info`` of one seat, per row (row 0 is empty).

        Each row's JSON text with the seat's info columns put back (every
        ``seat{s}_`` column beyond the built-in ones is one, see
        :func:`info_of`).
        """
        p = f"seat{seat}_"
        names = [n for n in self.table.column_names if n.startswith(p) and n not in _BUILTIN]
        rows = self.table.select([p + "info", *names]).to_pylist()
        return [row_info(row, seat) for row in rows]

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
                posture=np.array([[d[f"seat{s}_{n}"][i] for n in POSTURE] for s in (0, 1)]),
                posture_vel=np.array(
                    [[d[f"seat{s}_reach_vel"][i], d[f"seat{s}_height_vel"][i]] for s in (0, 1)]
                ),
                ball_pos_m=np.array([d["ball_x_m"][i], d["ball_z_m"][i]]),
                ball_vel_m_s=np.array([d["ball_vx_m_s"][i], d["ball_vz_m_s"][i]]),
                ball_spin_rad_s=d["ball_spin_rad_s"][i],
                holder=d["holder"][i],
                ball_on_floor=d["ball_on_floor"][i],
            )

"""The record of a session and its file format.

A trajectory is one row per control step (row 0 is the state right after
``reset``) with both seats' postures, hand positions and velocities, their
actions, the ball's state, the holder, the step's events, and each player's
``Decision.info``. On disk it is a directory::

    trajectory.parquet   the rows (pyarrow; pandas reads it directly)
    trajectory.json      sidecar: scenario, seed, package versions, parameters

While a session runs, rows go to ``trajectory.parts/part-NNNNNN.parquet``,
one complete Parquet file per flush (at least once per simulated second), so
a session killed half-way leaves readable parts; :meth:`Trajectory.load`
reads them when the final file is missing. Closing the writer compacts the
parts into ``trajectory.parquet``.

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


class TrajectoryWriter:
    """Collects rows in memory and, given a directory, writes them as they come.

    Args:
        meta: The sidecar's content (must be JSON-serialisable).
        info_fields: Per seat, the numeric ``Decision.info`` keys to keep as columns.
        directory: Where to write; ``None`` keeps the trajectory in memory only.
        flush_every: Rows per part file (the session passes one simulated second).
    """

    def __init__(
        self,
        meta: Mapping[str, Any],
        info_fields: Sequence[Sequence[str]] = ((), ()),
        directory: str | os.PathLike[str] | None = None,
        flush_every: int = 20,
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
        self._columns: dict[str, list[Any]] = {name: [] for name in self.schema.names}
        self._written = 0
        self._parts = 0
        if self.directory is not None:
            self.directory.mkdir(parents=True, exist_ok=True)
            shutil.rmtree(self.directory / PARTS_DIR, ignore_errors=True)
            (self.directory / DATA_FILE).unlink(missing_ok=True)
            (self.directory / PARTS_DIR).mkdir()
            self._write_meta({**self.meta, "status": "running"})

    def __len__(self) -> int:
        return len(self._columns["step"])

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
        """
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
        row["events"] = [e.__dict__ for e in events]
        for name, column in self._columns.items():
            column.append(row[name])
        if self.directory is not None and len(self) - self._written >= self.flush_every:
            self.flush()

    def table(self, start: int = 0) -> pa.Table:
        """The rows from ``start`` on, as an Arrow table."""
        return pa.table({n: c[start:] for n, c in self._columns.items()}, schema=self.schema)

    def flush(self) -> None:
        """Write the rows not yet on disk as one more part file."""
        if self.directory is None or self._written == len(self):
            return
        part = self.directory / PARTS_DIR / f"part-{self._parts:06d}.parquet"
        tmp = part.with_suffix(".tmp")
        pq.write_table(self.table(self._written), tmp)
        tmp.replace(part)  # a part is either complete or absent
        self._parts += 1
        self._written = len(self)

    def close(self, **run_info: Any) -> Trajectory:
        """Finish: compact the parts into one file, complete the sidecar."""
        meta = {**self.meta, "run": json.loads(to_json(run_info))} if run_info else self.meta
        trajectory = Trajectory(meta, self.table())
        if self.directory is not None:
            tmp = self.directory / (DATA_FILE + ".tmp")
            pq.write_table(trajectory.table, tmp)
            tmp.replace(self.directory / DATA_FILE)
            self._write_meta({**meta, "status": "complete", "rows": len(self)})
            shutil.rmtree(self.directory / PARTS_DIR, ignore_errors=True)
        return trajectory

    def abort(self, reason: str) -> None:
        """Keep what was recorded after a failure; mark the sidecar."""
        if self.directory is None:
            return
        try:
            self.flush()
        finally:  # the sidecar says what happened even if the flush failed
            meta = {**self.meta, "status": "aborted", "reason": reason, "rows": self._written}
            self._write_meta(meta)

    def _write_meta(self, meta: Mapping[str, Any]) -> None:
        assert self.directory is not None
        tmp = self.directory / (META_FILE + ".tmp")
        tmp.write_text(to_json(dict(meta)) + "\n")
        tmp.replace(self.directory / META_FILE)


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
        mine = {k: v for k, v in self.meta.items() if k not in ("run", "status", "rows")}
        theirs = {k: v for k, v in other.meta.items() if k not in ("run", "status", "rows")}
        return mine == theirs and tables_equal(self.table, other.table)

    __hash__ = None  # type: ignore[assignment]

    @classmethod
    def load(cls, path: str | os.PathLike[str]) -> Trajectory:
        """Read a trajectory directory (or its ``trajectory.parquet``).

        A directory without the final file (a session that was killed) is
        read from its part files: everything up to the last flush.

        Raises:
            FileNotFoundError: Nothing readable at ``path``.
        """
        path = Path(path)
        if path.suffix == ".parquet":
            if not path.is_file():
                raise FileNotFoundError(f"no trajectory at {path}")
            # Only a file named trajectory.parquet has the sidecar beside it.
            meta_file = path.parent / META_FILE
            has_meta = path.name == DATA_FILE and meta_file.exists()
            return cls(json.loads(meta_file.read_text()) if has_meta else {}, pq.read_table(path))
        directory = path
        meta_file = directory / META_FILE
        meta = json.loads(meta_file.read_text()) if meta_file.exists() else {}
        data = directory / DATA_FILE
        if data.exists():
            return cls(meta, pq.read_table(data))
        parts = sorted((directory / PARTS_DIR).glob("part-*.parquet"))
        if not parts:
            raise FileNotFoundError(f"no trajectory at {path}: neither {DATA_FILE} nor parts")
        return cls(meta, pa.concat_tables([pq.read_table(p) for p in parts]))

    def save(self, directory: str | os.PathLike[str]) -> Path:
        """Write this trajectory to ``directory``; return the directory."""
        directory = Path(directory)
        directory.mkdir(parents=True, exist_ok=True)
        pq.write_table(self.table, directory / DATA_FILE)
        (directory / META_FILE).write_text(to_json(self.meta) + "\n")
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

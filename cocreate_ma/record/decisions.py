"""Per-decision snapshots: every action's values at every decision, beside the trajectory.

A player that takes snapshots (:class:`~cocreate_ma.players.contracts.TakesSnapshots`;
the co-creation agent: :meth:`cocreate_ma.agent.CoCreationAgent.snapshot`) is
asked for one after every control step, or, if it also counts its decisions
(:class:`~cocreate_ma.players.contracts.CountsDecisions`), after each step
that count changed; each new decision becomes 125 rows of
``decisions.parquet`` in the run directory, one per action. Players without
the method are skipped, so a session of two partners writes no file.

Columns: ``seat`` (int8), ``decision`` (1, 2, ... per seat), ``step`` (the
trajectory row whose info holds the decision), ``t_s`` (the simulated time
the decision was taken at), ``action`` (0-124, the grid index of
:func:`cocreate_ma.agent.actions.action_grid`), ``chosen`` (the action the
agent took), and per rule type ``name`` (``partner``, ``ball``) the float32
columns ``info_{name}``, ``trust_{name}``, ``ruled_{name}``, ``habit_{name}``
and ``motiv_{name}`` (:data:`cocreate_ma.agent.agent.SNAPSHOT_KEYS`).

The recorder only reads the players, so a session with snapshots is the
same, row for row, as one without.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq

from cocreate_ma.players.contracts import CountsDecisions, TakesSnapshots
from cocreate_ma.record.arrow_columns import from_numpy

DECISIONS_FILE = "decisions.parquet"
_KEYS = ("seat", "decision", "step", "t_s", "action", "chosen")


class DecisionRecorder:
    """An ``on_step`` callback of :func:`cocreate_ma.session.run_session` that keeps snapshots.

    Args:
        players: The session's players, by seat.
        directory: The run directory to write :data:`DECISIONS_FILE` to on
            :meth:`close`, or None to keep the snapshots in memory only.
        then: Another ``on_step`` callback to call first (e.g. a video grabber).
    """

    def __init__(
        self,
        players: Sequence[Any],
        directory: str | os.PathLike[str] | None = None,
        then: Callable[[Any], None] | None = None,
    ) -> None:
        self.players = list(players)
        self.directory = Path(directory) if directory is not None else None
        self.then = then
        self._step = -1  # the first call comes after the reset: row 0
        self._last = [0] * len(self.players)
        self._columns: dict[str, list[np.ndarray]] = {}
        self._offers: list[tuple[bool, bool]] | None = None  # per seat: counts, snapshots

    def __call__(self, env: Any) -> None:
        """Record the decisions taken since the previous step."""
        if self.then is not None:
            self.then(env)
        self._step += 1
        if self._offers is None:
            # Asked once, after the players' reset, not every step: a
            # protocol check costs about 13 us.
            self._offers = [
                (isinstance(p, CountsDecisions), isinstance(p, TakesSnapshots))
                for p in self.players
            ]
        for seat, (player, (counts, snapshots)) in enumerate(
            zip(self.players, self._offers, strict=True)
        ):
            # A player that counts its decisions is asked for a snapshot only
            # after a new one: building one every step cost more than the rest.
            if counts and player.decision_count == self._last[seat]:
                continue
            snap = player.snapshot() if snapshots else None
            if snap is None or int(snap["decision"]) == self._last[seat]:
                continue
            self._last[seat] = int(snap["decision"])
            self._add(seat, snap)

    def _add(self, seat: int, snap: Mapping[str, Any]) -> None:
        n = next(v.size for v in snap.values() if np.ndim(v) == 1)
        chosen = int(snap["action"])
        fixed = {
            "seat": np.full(n, seat, np.int8),
            "decision": np.full(n, int(snap["decision"]), np.int32),
            "step": np.full(n, self._step, np.int32),
            "t_s": np.full(n, float(snap["t_s"])),
            "action": np.arange(n, dtype=np.int16),
            "chosen": np.arange(n) == chosen,
        }
        values = {k: np.asarray(v, np.float32) for k, v in snap.items() if np.ndim(v) == 1}
        if self._columns and set(values) | set(_KEYS) != set(self._columns):
            # Two agents with different rule types: keep the union, NaN elsewhere.
            for key in set(values) - set(self._columns):
                self._columns[key] = [np.full(len(c), np.nan, np.float32) for c in self._seat()]
        rows = {**fixed, **values}
        for key in set(self._columns) - set(rows):
            rows[key] = np.full(n, np.nan, np.float32)
        for key, column in rows.items():
            self._columns.setdefault(key, []).append(column)

    def _seat(self) -> list[np.ndarray]:
        return self._columns.get("seat", [])

    def __len__(self) -> int:
        """Decisions recorded, over both seats."""
        return len(self._seat())

    def table(self) -> pa.Table | None:
        """The snapshots as an Arrow table (columns as in the module docstring), or None."""
        if not self._columns:
            return None
        order = [*_KEYS, *sorted(k for k in self._columns if k not in _KEYS)]
        arrays = [from_numpy(np.concatenate(self._columns[k])) for k in order]
        return pa.Table.from_arrays(arrays, names=order)

    def close(self) -> Path | None:
        """Write :data:`DECISIONS_FILE` (atomically); return its path, or None if nothing."""
        table = self.table()
        if self.directory is None or table is None:
            return None
        self.directory.mkdir(parents=True, exist_ok=True)
        path = self.directory / DECISIONS_FILE
        tmp = path.with_suffix(".tmp")
        # Float values compress a third better split by byte, and then not dictionary-coded.
        floats = [c for c in table.column_names if c not in _KEYS]
        pq.write_table(
            table, tmp, compression="zstd", use_byte_stream_split=floats, use_dictionary=list(_KEYS)
        )
        tmp.replace(path)
        return path


def load(path: str | os.PathLike[str]) -> pa.Table:
    """Read the snapshots of a run directory (or a ``decisions.parquet``).

    Raises:
        FileNotFoundError: The run was recorded without snapshots.
    """
    path = Path(path)
    file = path if path.suffix == ".parquet" else path / DECISIONS_FILE
    if not file.is_file():
        raise FileNotFoundError(
            f"no {DECISIONS_FILE} in {file.parent} (the run was recorded without snapshots)"
        )
    return pq.read_table(file)


def rule_names(table: pa.Table) -> list[str]:
    """The rule types a snapshot table has values for (``partner``, ``ball``, ...)."""
    return sorted({c.split("_", 1)[1] for c in table.column_names if c.startswith("ruled_")})


def at(table: pa.Table, seat: int, t_s: float) -> pa.Table:
    """The 125 rows of the latest decision of ``seat`` taken at or before ``t_s``.

    Raises:
        ValueError: ``seat`` decided nothing up to ``t_s``.
    """
    seats = table.column("seat").to_numpy()
    times = table.column("t_s").to_numpy()
    mine = (seats == seat) & (times <= t_s + 1e-9)
    if not mine.any():
        raise ValueError(f"seat {seat} took no decision at or before {t_s:g} s")
    decision = table.column("decision").to_numpy()[mine].max()
    keep = (seats == seat) & (table.column("decision").to_numpy() == decision)
    return table.filter(pa.array(keep))

"""Chance baseline for the games: the time-shift surrogate of a trajectory.

A game is co-created when the two seats' acts are coupled in time: B reaches
*because* A extended. The surrogate keeps everything each seat did and
destroys only that coupling: seat 1's record is moved against seat 0's by
``shift_s`` seconds, **circularly** (what is pushed past the end of the
session comes back at its start, so the surrogate is as long as the session
and keeps all of both records). Each seat's own rhythm survives (an arm that
goes out still comes back), the timing between the seats does not. Running
the detectors on it (:func:`detect_shifted`) gives each game's rate by
chance, to report beside its rate in the real sessions. The shift must leave
more than ``min_shift_s`` (10 s) between the two records both ways round, so
no game whose cycles take less than that can survive the shift intact.

What moves with seat 1 (the ball is shared, so it is split by whose act it
is):

- every ``seat1_*`` column (posture, hand, actions, ``Decision.info`` and
  the agent's info columns);
- seat 1's own events: its hand's (``subject == "seat_1"``) and its grasps
  and releases of the ball;
- seat 1's holding: a row's ``holder`` is 1 where seat 1 held the ball in
  the row its record comes from, 0 where seat 0 held it in the row itself,
  and -1 (nobody) where neither did *or both would* (the ball cannot be in
  two hands).

What stays with seat 0: ``t_s`` and ``step``, every ``seat0_*`` column, the
ball's columns (position, velocity, spin, ``ball_on_floor``) and the free
ball's events (``land``, ``bounce``, ``roll_*``, ``cross``, ``turn``,
``stop``). So for the arm-only game (complementary arms) the shift is
clean; for the ball games the ball follows seat 0's record, and seat 1's
grasps and releases no longer meet the ball's flight: a pass, roll or
hand-back between the seats then happens only when seat 1's shifted acts
fall, by chance, where seat 0's record and the ball's make them fit. The
circular wrap joins the end of seat 1's record to its start once (at row
``shift``), which can add at most one arm move or event there.
"""

from __future__ import annotations

from collections.abc import Iterable
from typing import Any

import numpy as np
import pyarrow as pa

from cocreate_ma.games import Catalogue, detect
from cocreate_ma.record.trajectory import Trajectory

#: Least time between the two records, both ways round the circle.
MIN_SHIFT_S = 10.0


def _seat1_own(event: dict[str, Any]) -> bool:
    """Whether an event is seat 1's own act (its hand's, or its grasp / release)."""
    return event["subject"] == "seat_1" or (
        event["kind"] in ("grasp", "release") and event["seat"] == 1
    )


def shift_rows(trajectory: Trajectory, shift_s: float | None = None) -> int:
    """The shift in rows (half the session when ``shift_s`` is None)."""
    n = len(trajectory)
    if n < 2:
        return 0
    t = trajectory.column("t_s")
    dt = float(t[1] - t[0])
    return n // 2 if shift_s is None else round(shift_s / dt) % n


def time_shift(
    trajectory: Trajectory, shift_s: float | None = None, *, min_shift_s: float = MIN_SHIFT_S
) -> Trajectory:
    """The time-shift surrogate: seat 1's record moved circularly by ``shift_s``.

    See the module docstring for what moves and what stays. The input is not
    modified; the result has the same schema and length, and its ``meta``
    gains ``"surrogate": {"kind": "time_shift", "shift_s", "rows"}``.

    Args:
        trajectory: The recorded session.
        shift_s: How far seat 1's record moves later (seconds, taken modulo
            the session's length); None for half the session, the largest
            shift possible.
        min_shift_s: The shift must leave more than this between the two
            records both ways round (``shift`` and ``length - shift``).

    Raises:
        ValueError: The shift (or the session) is too short for that.
    """
    n = len(trajectory)
    rows = shift_rows(trajectory, shift_s)
    t = trajectory.column("t_s")
    dt = float(t[1] - t[0]) if n >= 2 else 0.0
    gap_s = min(rows, n - rows) * dt
    if not gap_s > min_shift_s:
        raise ValueError(
            f"time_shift: a shift of {rows * dt:.2f} s in a session of {n * dt:.2f} s leaves "
            f"only {gap_s:.2f} s between the records; it must be more than {min_shift_s} s"
        )
    source = (np.arange(n) - rows) % n  # row i of seat 1 comes from row source[i]
    table = trajectory.table
    columns: dict[str, Any] = {}
    for name in table.column_names:
        column = table.column(name)
        columns[name] = column.take(pa.array(source)) if name.startswith("seat1_") else column
    holder = trajectory.column("holder").astype(int)
    held0 = holder == 0
    held1 = holder[source] == 1
    columns["holder"] = pa.array(
        np.where(held0 & ~held1, 0, np.where(held1 & ~held0, 1, -1)).astype(np.int8)
    )
    events = table.column("events").to_pylist()
    moved = []
    for i in range(n):
        kept = [e for e in events[i] if not _seat1_own(e)]
        came = [{**e, "t_s": float(t[i])} for e in events[source[i]] if _seat1_own(e)]
        moved.append(kept + came)
    columns["events"] = pa.array(moved, type=table.schema.field("events").type)
    shifted = pa.table(columns, schema=table.schema)
    meta = {
        **trajectory.meta,
        "surrogate": {"kind": "time_shift", "shift_s": rows * dt, "rows": rows},
    }
    return Trajectory(meta, shifted)


def detect_shifted(
    trajectory: Trajectory,
    shift_s: float | None = None,
    games: Iterable[str] | None = None,
) -> Catalogue:
    """The named detectors (all by default) on the surrogate, without motif discovery.

    Returns:
        A :class:`~cocreate_ma.games.Catalogue`: what chance alone would
        have counted in this session.
    """
    return detect(time_shift(trajectory, shift_s), games=games, discover_motifs=False)

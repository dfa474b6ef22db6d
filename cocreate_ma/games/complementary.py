"""Complementary arms.

One cycle: A extends while B pulls back, then A pulls back while B extends.
Each half is a *complementary move*: two consecutive arm moves of the two
seats in opposite directions (one arm going out, reach above ``out_reach``;
the other going in, below ``in_reach``), at most ``max_lag_s`` apart, after
which the arms rest in that opposite configuration for ``dwell`` seconds
(until the next arm move) with ``dwell >= min_dwell_s`` and ``lag <=
max_lag_fraction * dwell``. The last rule is what tells "while" from "after":
in a feint (A out, B out, A in, B in, evenly spaced) every opposite pair is
followed by an equally long same-direction phase, so it is not
complementary. Halves must alternate (who extends), each beginning within
``max_gap_s`` of the end of the one before; an arm move with no opposite
partner ends the run. The initiator is the seat that extends in the first
half. The ball plays no part: a grasp or release ends the run (so the
counter-moves of a hand-over or a pick-up are not mistaken for this game).
"""

from __future__ import annotations

from cocreate_ma.games.base import ArmMove, Detection, Series, Unit, runs
from cocreate_ma.trajectory import Trajectory

NAME = "complementary"


def detect(
    trajectory: Trajectory,
    *,
    out_reach: float = 0.6,
    in_reach: float = 0.45,
    max_lag_s: float = 1.5,
    min_dwell_s: float = 0.3,
    max_lag_fraction: float = 0.5,
    max_gap_s: float = 6.0,
) -> list[Detection]:
    """Runs of complementary arm moves (see the module docstring)."""
    series = Series(trajectory)
    moves = series.arm_moves(out_reach, in_reach)
    end_s = float(series.t_s[-1]) if len(series.t_s) else 0.0
    timed: list[tuple[float, Unit]] = [
        (e.t_s, None) for e in series.events if e.kind in ("grasp", "release")
    ]
    # Moves grouped by time, so that simultaneous moves have no order (the
    # seats must be treated alike).
    slots: list[list[ArmMove]] = []
    for m in moves:
        if slots and slots[-1][0].t_s == m.t_s:
            slots[-1].append(m)
        else:
            slots.append([m])
    k = 0
    while k < len(slots):
        slot = slots[k]
        other: ArmMove | None
        if len(slot) == 2:
            first, other = slot
            nxt = k + 1
        else:
            first = slot[0]
            following = slots[k + 1] if k + 1 < len(slots) else []
            other = next((m for m in following if m.seat != first.seat), None)
            nxt = k + 2
        if other is None or other.out == first.out:
            timed.append((first.t_s, None))
            k += 1
            continue
        lag = other.t_s - first.t_s
        dwell = (slots[nxt][0].t_s if nxt < len(slots) else end_s) - other.t_s
        if lag <= max_lag_s and dwell >= min_dwell_s and lag <= max_lag_fraction * dwell:
            extender = first.seat if first.out else other.seat
            timed.append((first.t_s, (extender, first.t_s, other.t_s)))
            k = nxt
        else:
            timed.append((first.t_s, None))
            k += 1
    timed.sort(key=lambda item: (item[0], item[1] is not None))
    units = [unit for _, unit in timed]
    return runs(NAME, series, units, per_cycle=2, max_gap_s=max_gap_s)

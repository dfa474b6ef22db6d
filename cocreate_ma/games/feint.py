"""Feint passing.

One cycle, A the feinter (the seat holding the ball) and B the reacher:

1. **A extends with the ball**: A's reach goes above ``out_reach`` while A
   holds the ball;
2. **B reaches while A is still out**: B's reach goes above ``out_reach``
   after A's extension and at least ``min_lead_s`` before A's pull-back
   *begins* (A's last ``retract_start`` event before A's reach falls below
   ``in_reach``). The lead is what makes A's pull-back an answer to B's
   reach: B must be out early enough for A to have seen it. An arm that
   goes out at the very moment A pulls back (as in complementary arms
   played while holding the ball) is no reach for the ball;
3. **A pulls back without letting go**: A's reach falls below ``in_reach``,
   with A holding the ball at every row from its extension until then;
4. **B pulls back**: B's reach falls below ``in_reach``, no earlier than A's.

The whole cycle (A's extension to B's pull-back) takes at most
``max_cycle_s``. The next cycle (A extends with the ball again) must begin
within ``max_gap_s`` of B pulling back; roles stay the same. An extension
with the ball that does not go this way (B never reaches, reaches too late,
or takes the ball) ends the run. The initiator is A.
"""

from __future__ import annotations

from cocreate_ma.games.base import Detection, Series, Unit, next_move, runs
from cocreate_ma.record.trajectory import Trajectory
from cocreate_ma.world.observation import EXTENDED_REACH, RETRACTED_REACH

NAME = "feint"


def pull_back_start(series: Series, seat: int, out_s: float, in_s: float) -> float:
    """When ``seat``'s pull-back began: its last ``retract_start`` in (out_s, in_s].

    Falls back to ``in_s`` (the moment its reach fell below ``in_reach``)
    when no such event was recorded.
    """
    starts = [
        e.t_s
        for e in series.events
        if e.kind == "retract_start" and e.seat == seat and out_s < e.t_s <= in_s
    ]
    return max(starts, default=in_s)


def detect(
    trajectory: Trajectory,
    *,
    out_reach: float = EXTENDED_REACH,
    in_reach: float = RETRACTED_REACH,
    min_lead_s: float = 0.2,
    max_cycle_s: float = 10.0,
    max_gap_s: float = 8.0,
) -> list[Detection]:
    """Runs of feints (see the module docstring)."""
    series = Series(trajectory)
    moves = series.arm_moves(out_reach, in_reach)
    units: list[Unit] = []
    resume_s = -1.0
    for m in moves:
        if not m.out or m.t_s <= resume_s:
            continue
        a, b = m.seat, 1 - m.seat
        row = int(abs(series.t_s - m.t_s).argmin())
        if series.holder[row] != a:
            continue  # an arm going out without the ball is no feint
        a_in = next_move(moves, a, m.t_s)
        b_out = next_move(moves, b, m.t_s)
        b_in = next_move(moves, b, b_out.t_s) if b_out is not None else None
        ok = (
            a_in is not None
            and not a_in.out
            and b_out is not None
            and b_out.out
            and b_out.t_s <= pull_back_start(series, a, m.t_s, a_in.t_s) - min_lead_s
            and b_in is not None
            and not b_in.out
            and b_in.t_s >= a_in.t_s
            and b_in.t_s - m.t_s <= max_cycle_s
            and series.held_throughout(a, m.t_s, a_in.t_s)
        )
        if ok and b_in is not None:
            units.append((a, m.t_s, b_in.t_s))
            resume_s = b_in.t_s
        else:
            units.append(None)
    return runs(NAME, series, units, per_cycle=1, max_gap_s=max_gap_s)

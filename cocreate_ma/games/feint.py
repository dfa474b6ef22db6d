"""Feint passing.

One cycle: A, holding the ball, extends its arm (reach above ``out_reach``);
B then extends too; A pulls back (reach below ``in_reach``) without ever
letting go; then B pulls back. A holds the ball from its extension to its
pull-back, and the whole cycle takes at most ``max_cycle_s``. The next cycle
(A extends again with the ball) must begin within ``max_gap_s`` of B pulling
back; roles stay the same. An extension with the ball that does not go this
way (B never reaches, or takes the ball) ends the run. The initiator is A.
"""

from __future__ import annotations

from cocreate_ma.games.base import Detection, Series, Unit, next_move, runs
from cocreate_ma.trajectory import Trajectory

NAME = "feint"


def detect(
    trajectory: Trajectory,
    *,
    out_reach: float = 0.6,
    in_reach: float = 0.45,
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
            and b_out.t_s <= a_in.t_s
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

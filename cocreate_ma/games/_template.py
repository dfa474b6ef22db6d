"""Template for a new game detector: copy this file, rename, fill in.

A detector is a pure function ``detect(trajectory) -> list[Detection]``
that reads the trajectory's events and state columns (never the physics).
Build it from the pieces in :mod:`cocreate_ma.games.base`: ``transfers``
(the ball going from hand to hand), ``Series.arm_moves`` (arms going out and
in), and ``runs``, which turns the parts of cycles you found ("units") into
detections with cycle counts, initiators, and the agent's ruled and
prediction error per cycle.

State the game precisely in the module docstring (one cycle, tolerances,
gaps), register it (``cocreate_ma.games.register(NAME, detect)``, or the
entry-point group ``cocreate_ma.games`` from your own package; on the
command line ``cocreate games TRAJ --detector mymodule:detect``), and test
it on scripted performances of the game in the real env:
``cocreate_ma.testing.check_detector(detect, game, near_misses=[...])``,
where ``game(k)`` is the script of k cycles (``cocreate_ma.testing.perform``
plays one; see ``docs/tutorial_detector.md``).

The example below is a game the motif discovery turns up between two
players who imitate each other: **mirroring**. One cycle: A's arm goes out,
then B's; A's goes in, then B's (the ball stays put: neither holds it). It is
not part of the bundled catalogue.
"""

from __future__ import annotations

from cocreate_ma.games.base import Detection, Series, Unit, next_move, runs
from cocreate_ma.record.trajectory import Trajectory

NAME = "mirroring"


def detect(
    trajectory: Trajectory, *, max_lag_s: float = 2.0, max_gap_s: float = 6.0
) -> list[Detection]:
    """Runs of one arm following the other out and in (see the module docstring)."""
    series = Series(trajectory)
    moves = series.arm_moves()

    units: list[Unit] = []
    resume_s = -1.0
    for a_out in moves:
        if not a_out.out or a_out.t_s <= resume_s:
            continue
        a, b = a_out.seat, 1 - a_out.seat
        b_out = next_move(moves, b, a_out.t_s)
        a_in = next_move(moves, a, a_out.t_s)
        b_in = next_move(moves, b, b_out.t_s) if b_out is not None else None
        if (
            b_out is not None
            and a_in is not None
            and b_in is not None
            and b_out.out
            and not a_in.out
            and not b_in.out
            and b_out.t_s - a_out.t_s <= max_lag_s
            and b_out.t_s < a_in.t_s < b_in.t_s <= a_in.t_s + max_lag_s
            and series.held_throughout(-1, a_out.t_s, b_in.t_s)
        ):
            units.append((a, a_out.t_s, b_in.t_s))
            resume_s = b_in.t_s
        else:
            units.append(None)
    return runs(NAME, series, units, per_cycle=1, max_gap_s=max_gap_s)

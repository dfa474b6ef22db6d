"""Passing back and forth.

One cycle: the ball goes from A's hand to B's hand and back to A's, without
resting on the floor. Each half is a *pass*: a release by one seat and a
grasp by the other within ``max_flight_s``, with the ball never on the floor
in between (a hand-over has zero flight; a toss some; a roll is no pass).
The pass back must start (B's release) within ``max_gap_s`` of B's grasp.
Any other transfer (a drop, a ball the giver takes back) ends the run. The
initiator is the first giver.
"""

from __future__ import annotations

from cocreate_ma.games.base import Detection, Series, Unit, runs, transfers
from cocreate_ma.record.trajectory import Trajectory

NAME = "passing"


def detect(
    trajectory: Trajectory, *, max_flight_s: float = 2.0, max_gap_s: float = 8.0
) -> list[Detection]:
    """Runs of passes back and forth (see the module docstring)."""
    series = Series(trajectory)
    units: list[Unit] = []
    for t in transfers(series.events):
        is_pass = (
            t.grasp is not None
            and t.taker == 1 - t.giver
            and not t.landed
            and t.duration_s <= max_flight_s
            and not series.free_on_floor(t.release.t_s, t.grasp.t_s)
        )
        if is_pass and t.grasp is not None:
            units.append((t.giver, t.release.t_s, t.grasp.t_s))
        else:
            units.append(None)
    return runs(NAME, series, units, per_cycle=2, max_gap_s=max_gap_s)

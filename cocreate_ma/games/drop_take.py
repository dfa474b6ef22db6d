"""Dropping and taking.

One cycle: A drops the ball on its own side (a release followed by a landing
with the ball on A's half), B picks it up from the floor (a grasp with the
ball at most ``low_m`` high, within ``max_pick_s`` of the drop) and hands it
to A (a pass: B's release, A's grasp, no landing, within ``max_flight_s``),
A takes it. The next cycle must begin (A drops again) within ``max_gap_s``
of A taking it; roles stay the same. A drop nobody picks up, or picked up by
the dropper, ends the run. The initiator is the dropper.
"""

from __future__ import annotations

from cocreate_ma.games.base import Detection, Series, Transfer, Unit, runs, transfers
from cocreate_ma.trajectory import Trajectory

NAME = "drop_take"


def _on_own_side(t: Transfer) -> bool:
    land = t.first_land
    return land is not None and (land.x_m < 0 if t.giver == 0 else land.x_m > 0)


def detect(
    trajectory: Trajectory,
    *,
    low_m: float = 0.2,
    max_pick_s: float = 10.0,
    max_flight_s: float = 2.0,
    max_gap_s: float = 10.0,
) -> list[Detection]:
    """Runs of drop-pick-hand-take cycles (see the module docstring)."""
    series = Series(trajectory)
    moves = transfers(series.events)
    units: list[Unit] = []
    i = 0
    while i < len(moves):
        drop = moves[i]
        hand = moves[i + 1] if i + 1 < len(moves) else None
        picked = (
            drop.grasp is not None
            and drop.taker == 1 - drop.giver
            and drop.landed
            and _on_own_side(drop)
            and drop.grasp.z_m <= low_m
            and drop.duration_s <= max_pick_s
        )
        handed = (
            hand is not None
            and hand.grasp is not None
            and hand.giver == drop.taker
            and hand.taker == drop.giver
            and not hand.landed
            and hand.duration_s <= max_flight_s
        )
        if picked and handed and hand is not None and hand.grasp is not None:
            units.append((drop.giver, drop.release.t_s, hand.grasp.t_s))
            i += 2
        else:
            units.append(None)
            i += 1
    return runs(NAME, series, units, per_cycle=1, max_gap_s=max_gap_s)

"""Dropping and taking.

One cycle, A the dropper and B the taker:

1. **A drops** the ball on its own side: A releases it and it lands (a
   ``land`` event) on A's half of the floor;
2. **B picks it up** from the floor on A's side: B's grasp comes within
   ``max_pick_s`` of the release, with the ball at most ``low_m`` high, and
   the ball never crossed the middle toward B in between (a ball that rolls
   over to B is a roll, :mod:`~cocreate_ma.games.rolling`, not a drop);
3. **B hands it back** to A, hand to hand: B's release and A's grasp within
   ``max_flight_s``, with the ball neither landing, nor rolling, nor lying
   free on the floor in between (a ball rolled back along the floor is not
   handed back, so a rolling game is never also drop-take);
4. **A takes it**: the cycle ends at A's grasp.

The next cycle must begin (A drops again) within ``max_gap_s`` of A taking
it; roles stay the same. A drop nobody picks up, picked up by the dropper,
or returned any other way ends the run. The initiator is the dropper.
"""

from __future__ import annotations

from cocreate_ma.games.base import Detection, Series, Transfer, Unit, runs, transfers
from cocreate_ma.record.trajectory import Trajectory

NAME = "drop_take"


def _on_own_side(t: Transfer) -> bool:
    land = t.first_land
    return land is not None and (land.x_m < 0 if t.giver == 0 else land.x_m > 0)


def _rolled(series: Series, t: Transfer) -> bool:
    """Whether the ball started rolling between ``t``'s release and grasp."""
    end_s = t.grasp.t_s if t.grasp is not None else float("inf")
    return any(e.kind == "roll_start" and t.release.t_s <= e.t_s <= end_s for e in series.events)


def is_drop_pick(drop: Transfer, *, low_m: float, max_pick_s: float) -> bool:
    """Steps 1-2: ``drop.giver`` drops on its side, the other seat picks it up there."""
    return (
        drop.grasp is not None
        and drop.taker == 1 - drop.giver
        and drop.landed
        and _on_own_side(drop)
        and not any(c.seat == drop.taker for c in drop.crossed)
        and drop.grasp.z_m <= low_m
        and drop.duration_s <= max_pick_s
    )


def is_hand_back(series: Series, hand: Transfer, drop: Transfer, *, max_flight_s: float) -> bool:
    """Steps 3-4: the picker hands the ball to the dropper, hand to hand."""
    return (
        hand.grasp is not None
        and hand.giver == drop.taker
        and hand.taker == drop.giver
        and not hand.landed
        and hand.duration_s <= max_flight_s
        and not _rolled(series, hand)
        and not series.free_on_floor(hand.release.t_s, hand.grasp.t_s)
    )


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
        if (
            hand is not None
            and hand.grasp is not None
            and is_drop_pick(drop, low_m=low_m, max_pick_s=max_pick_s)
            and is_hand_back(series, hand, drop, max_flight_s=max_flight_s)
        ):
            units.append((drop.giver, drop.release.t_s, hand.grasp.t_s))
            i += 2
        else:
            units.append(None)
            i += 1
    return runs(NAME, series, units, per_cycle=1, max_gap_s=max_gap_s)

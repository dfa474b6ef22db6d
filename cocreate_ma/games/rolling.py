"""Rolling and catching.

One cycle: A releases the ball low, it rolls along the floor across the
middle, B catches it low; then the same from B back to A. Each half is a
*roll*: a release with the ball's centre at most ``low_m`` above the floor
(it may drop that little and land), a ``roll_start``, a free crossing of the
middle toward B, and a grasp by B with the ball at most ``low_m`` high,
within ``max_roll_s`` of the release. The roll back must be released within
``max_gap_s`` of the catch. Anything else (a roll that stops short and is
fetched back, a throw) ends the run. The initiator is the first roller.
"""

from __future__ import annotations

from cocreate_ma.games.base import Detection, Series, Unit, runs, transfers
from cocreate_ma.record.trajectory import Trajectory

NAME = "rolling"


def detect(
    trajectory: Trajectory,
    *,
    low_m: float = 0.25,
    max_roll_s: float = 5.0,
    max_gap_s: float = 8.0,
) -> list[Detection]:
    """Runs of rolls back and forth (see the module docstring)."""
    series = Series(trajectory)
    releases = {id(t.release): t for t in transfers(series.events)}
    rolled = {
        key
        for key, t in releases.items()
        if any(
            e.kind == "roll_start" and t.release.t_s <= e.t_s <= (t.grasp.t_s if t.grasp else 1e18)
            for e in series.events
        )
    }
    units: list[Unit] = []
    for key, t in releases.items():
        g = t.grasp
        is_roll = (
            g is not None
            and key in rolled
            and t.taker == 1 - t.giver
            and t.release.z_m <= low_m
            and g.z_m <= low_m
            and any(c.seat == t.taker for c in t.crossed)
            and t.duration_s <= max_roll_s
        )
        units.append((t.giver, t.release.t_s, g.t_s) if is_roll and g is not None else None)
    return runs(NAME, series, units, per_cycle=2, max_gap_s=max_gap_s)

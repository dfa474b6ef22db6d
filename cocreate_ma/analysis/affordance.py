"""What a world affords: which grid postures take a resting ball.

A world affords taking a resting ball when a hand sent, already closed, from
the start posture to a grid posture holds the ball once it gets there. This
module counts such postures over the 25 reach × height levels of the agent's
grid (:data:`~cocreate_ma.agent.actions.LEVELS`), for a ball at rest at the
middle and wherever a ball dropped from either hand comes to rest, with the
real pybullet world: nothing here is a model of the physics.

``python -m cocreate_ma.analysis.affordance [--world NAME]`` prints the
table; :func:`take_grid` gives one 5 × 5 grid.
"""

from __future__ import annotations

import argparse
import json
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from cocreate_ma.agent.actions import LEVELS
from cocreate_ma.world.config import WorldConfig, world_preset

if TYPE_CHECKING:
    from cocreate_ma.world.physics import World

#: Where every hand starts (the env's reset posture, without its jitter).
START = (0.3, 0.5)
#: Grasp of a closed hand (the agent's fourth level).
CLOSED = 0.7
#: Time a hand has to get there and take the ball.
MOVE_S = 1.5
#: Height from which a ball is dropped to find a rest point.
DROP_HEIGHT = 0.5


@dataclass(frozen=True)
class RestPoint:
    """Where a ball comes to rest.

    Attributes:
        label: How it got there ("middle", or "seat 0 drop at reach 0.5").
        x_m: Its world x.
        z_m: Its world z.
    """

    label: str
    x_m: float
    z_m: float


def _world(config: WorldConfig) -> World:
    # Imported here: importing this module never needs pybullet.
    from cocreate_ma.world.physics import World

    return World(config)


def rest_point(config: WorldConfig, seat: int, reach: float, settle_s: float = 12.0) -> RestPoint:
    """Where a ball dropped from ``seat``'s hand at ``reach`` (height 0.5) comes to rest.

    The hand opens at once and stays still; the ball falls, bounces and
    rolls until it has moved less than a millimetre in half a second (or
    ``settle_s`` passes).
    """
    world = _world(config)
    try:
        postures = np.array([[*START, 0.2], [*START, 0.2]])
        postures[seat] = (reach, DROP_HEIGHT, 0.8)
        world.reset(postures, seat, np.zeros(2))
        postures[seat, 2] = 0.0
        world.set_targets(postures)
        window = int(0.5 * config.control_hz)
        trail: list[np.ndarray] = []
        for _ in range(int(settle_s * config.control_hz)):
            state = world.step()
            trail.append(state.ball_pos_m.copy())
            if len(trail) > window and np.abs(trail[-1] - trail[-1 - window]).max() < 1e-3:
                break
        x, z = (float(v) for v in trail[-1])
    finally:
        world.close()
    return RestPoint(f"seat {seat} drop at reach {reach:g}", x, z)


def take_grid(config: WorldConfig, seat: int, ball_xz: Sequence[float]) -> np.ndarray:
    """Which of the 25 grid postures take a ball resting at ``ball_xz``.

    Args:
        config: The world.
        seat: The hand that goes (the other waits at the start posture, open).
        ball_xz: The resting ball's centre.

    Returns:
        Booleans of shape (5, 5): ``[i_reach, i_height]`` is True when the
        hand, closed from the start posture and sent to that posture, holds
        the ball :data:`MOVE_S` later.
    """
    taken = np.zeros((len(LEVELS), len(LEVELS)), dtype=bool)
    world = _world(config)
    try:
        for i, reach in enumerate(LEVELS):
            for j, height in enumerate(LEVELS):
                postures = np.array([[*START, 0.2], [*START, 0.2]])
                postures[seat, 2] = CLOSED
                world.reset(postures, -1, np.asarray(ball_xz, dtype=float))
                postures[seat, :2] = (reach, height)
                world.set_targets(postures)
                for _ in range(int(MOVE_S * config.control_hz)):
                    state = world.step()
                taken[i, j] = state.holder == seat
    finally:
        world.close()
    return taken


def rest_points(config: WorldConfig) -> list[RestPoint]:
    """The middle, and where balls dropped from each hand at each reach level rest."""
    points = [RestPoint("middle", 0.0, config.rest_z(0.0))]
    for seat in (0, 1):
        points += [rest_point(config, seat, reach) for reach in LEVELS]
    return points


def affordance_table(config: WorldConfig) -> list[dict[str, object]]:
    """Per rest point and seat, the share of the 25 postures that take the ball.

    Rest points closer than a centimetre to one already listed are counted once.
    """
    rows: list[dict[str, object]] = []
    seen: list[RestPoint] = []
    for point in rest_points(config):
        if any(abs(point.x_m - p.x_m) < 0.01 and abs(point.z_m - p.z_m) < 0.01 for p in seen):
            continue
        seen.append(point)
        row: dict[str, object] = {"rest_point": point.label, "x_m": round(point.x_m, 3)}
        for seat in (0, 1):
            grid = take_grid(config, seat, (point.x_m, point.z_m))
            row[f"seat_{seat}"] = int(grid.sum())
            row[f"seat_{seat}_postures"] = [
                f"{LEVELS[i]:g}/{LEVELS[j]:g}" for i, j in zip(*np.nonzero(grid), strict=True)
            ]
        rows.append(row)
    return rows


def grid_figure(grid: np.ndarray) -> str:
    """A take grid as text: heights from the top down, reaches left to right, ``#`` takes."""
    lines = ["height \\ reach " + " ".join(f"{r:g}" for r in LEVELS)]
    for j in reversed(range(len(LEVELS))):
        cells = "   ".join("#" if grid[i, j] else "." for i in range(len(LEVELS)))
        lines.append(f"{LEVELS[j]:>14g}  {cells}")
    return "\n".join(lines)


def main(argv: Sequence[str] | None = None) -> int:
    """Print the affordance table of a named world, one JSON line per rest point."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--world", default="default", help="a world preset name")
    parser.add_argument(
        "--figure", action="store_true", help="also draw seat 0's grid for a ball in the middle"
    )
    args = parser.parse_args(argv)
    config = world_preset(args.world)
    for row in affordance_table(config):
        print(json.dumps(row))
    if args.figure:
        print(grid_figure(take_grid(config, 0, (0.0, config.rest_z(0.0)))))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

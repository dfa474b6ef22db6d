"""The layout of a seat's observation vector: names, indices and bounds.

A pure module (no pybullet) so players can read observations by name without
importing the physics. Every quantity is ego-centric: "reach" coordinates run
from the observing seat's own body (0) toward the other seat, in units of one
hand's reach range, so a ball at the observer's fully extended hand has
``ball_reach`` 1. "height" runs from the floor (0: a ball resting on the floor,
or a hand holding it there) to the top of the hands' range (1). Velocities are
in those units per second. Seat 1's vector is the mirror image of seat 0's, so
one policy plays either seat unchanged.

The other seat's posture is given in *its own* ego frame (its reach from its
own body), which is what makes the layout symmetric; ``other_hand_reach`` is
where the other's hand is in the observer's reach frame (heights share one
frame), so "reach toward the other's hand" needs no geometry.
"""

from __future__ import annotations

from typing import Final

import numpy as np

#: Field names, in order.
FIELDS: Final[tuple[str, ...]] = (
    "own_reach",
    "own_height",
    "own_grasp",
    "own_reach_vel",
    "own_height_vel",
    "other_reach",
    "other_height",
    "other_grasp",
    "other_reach_vel",
    "other_height_vel",
    "ball_reach",
    "ball_height",
    "ball_reach_vel",
    "ball_height_vel",
    "i_hold",
    "other_holds",
    "other_hand_reach",
)

#: Index of each field in the observation vector.
INDEX: Final[dict[str, int]] = {name: i for i, name in enumerate(FIELDS)}

#: Index slices of the postures, for convenience.
OWN_POSTURE: Final[slice] = slice(0, 3)
OTHER_POSTURE: Final[slice] = slice(5, 8)

#: Hand speed bound in posture units per second (the env's speed limit is lower).
HAND_VEL_BOUND: Final[float] = 4.0
#: Ball speed bound in reach units per second; faster balls are clipped.
BALL_VEL_BOUND: Final[float] = 20.0
#: Ball position bounds (reach, height). The ball can lie between the two
#: bodies, so its reach runs a little below 0 and well beyond 1.
BALL_REACH_BOUNDS: Final[tuple[float, float]] = (-0.5, 2.5)
BALL_HEIGHT_BOUNDS: Final[tuple[float, float]] = (-0.2, 6.0)


def bounds() -> tuple[np.ndarray, np.ndarray]:
    """Return the (low, high) float32 bounds of the observation vector."""
    low = np.zeros(len(FIELDS), dtype=np.float32)
    high = np.ones(len(FIELDS), dtype=np.float32)
    for name in ("own_reach_vel", "own_height_vel", "other_reach_vel", "other_height_vel"):
        low[INDEX[name]], high[INDEX[name]] = -HAND_VEL_BOUND, HAND_VEL_BOUND
    for name in ("ball_reach_vel", "ball_height_vel"):
        low[INDEX[name]], high[INDEX[name]] = -BALL_VEL_BOUND, BALL_VEL_BOUND
    low[INDEX["ball_reach"]], high[INDEX["ball_reach"]] = BALL_REACH_BOUNDS
    low[INDEX["other_hand_reach"]], high[INDEX["other_hand_reach"]] = BALL_REACH_BOUNDS
    low[INDEX["ball_height"]], high[INDEX["ball_height"]] = BALL_HEIGHT_BOUNDS
    return low, high


class View:
    """Named, read-only access to one observation vector (``view.ball_reach``)."""

    __slots__ = ("vector",)

    def __init__(self, vector: np.ndarray) -> None:
        self.vector = vector

    def __getattr__(self, name: str) -> float:
        try:
            return float(self.vector[INDEX[name]])
        except KeyError:
            raise AttributeError(f"no observation field {name!r}; fields: {FIELDS}") from None

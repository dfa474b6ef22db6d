"""Action frames: where a grid action puts the hand, read relative to what it aims at.

Pure geometry on a seat's ego-centric observation (no pybullet), shared by
the agent's relative actions (:mod:`cocreate_ma.agent.actions`) and the
baseline that acts at random in the same frame
(:class:`~cocreate_ma.players.baselines.RandomPlayer` with ``relative``).
"""

from __future__ import annotations

from typing import Final

import numpy as np

from cocreate_ma.world.observation import INDEX

__all__ = [
    "ANCHOR_HEIGHT_LEVEL",
    "ANCHOR_REACH_LEVEL",
    "LET_GO_GRASP",
    "anchor",
    "hands_over",
    "other_grips_ball",
    "other_has_hold",
    "relative_posture",
]

#: The relative frame's reach level that puts the hand at its anchor.
ANCHOR_REACH_LEVEL: Final[float] = 0.7
#: The relative frame's height level at the anchor's height.
ANCHOR_HEIGHT_LEVEL: Final[float] = 0.3
#: The grasp a hand handing the ball over opens to (the grid's lowest level).
LET_GO_GRASP: Final[float] = 0.1


def anchor(
    observation: np.ndarray, grip_reach: float, holding: bool | None = None
) -> tuple[float, float]:
    """The hand posture (reach, height) at the thing an action aims at.

    Without the ball, that is the ball: the posture whose hand has the ball
    just in front of it, where a closed hand takes it. With the ball, it is
    the other's hand: the posture that holds my ball against it, where the
    other can take it. Both come from the ego-centric observation alone
    (:mod:`cocreate_ma.world.observation`), clipped to the hand's range.

    Args:
        observation: A seat's observation vector.
        grip_reach: The world's ``Geometry.grip_reach`` (hand radius plus ball
            radius, in reach units).
        holding: Which anchor: the other's hand (True) or the ball (False);
            None reads it from the observation. A player fixes it when it
            decides, so an action decided without the ball keeps aiming at
            the ball (then in its own hand) for its whole interval, rather
            than taking the ball and carrying it on to the other.
    """
    o = observation
    if holding is None:
        holding = bool(o[INDEX["i_hold"]] > 0.5)
    if holding:
        reach = o[INDEX["other_hand_reach"]] - 2.0 * grip_reach
        height = o[INDEX["other_height"]]
    else:
        reach = o[INDEX["ball_reach"]] - grip_reach
        height = o[INDEX["ball_height"]]
    return min(max(float(reach), 0.0), 1.0), min(max(float(height), 0.0), 1.0)


def relative_posture(levels: np.ndarray, at: tuple[float, float]) -> np.ndarray:
    """The target posture of a grid action read in the frame of an anchor.

    The reach level is a share of the way from my body to the anchor:
    :data:`ANCHOR_REACH_LEVEL` is at it, the lowest level about a seventh of
    the way, the highest 0.29 beyond it. The height level is an offset from
    the anchor's height: :data:`ANCHOR_HEIGHT_LEVEL` is level with it, each
    level 0.2 above the last. Grasp is the grid's own. So action
    ``(0.7, 0.3, 0.7)`` is "take the ball" wherever the ball lies, and, with
    the ball in hand, "give it into the other's hand" wherever that hand is.

    Args:
        levels: (3,) the action's grid posture (:func:`action_grid` row).
        at: The anchor (reach, height), from :func:`anchor`.
    """
    reach = at[0] * levels[0] / ANCHOR_REACH_LEVEL
    height = at[1] + (levels[1] - ANCHOR_HEIGHT_LEVEL)
    return np.array([min(max(reach, 0.0), 1.0), min(max(height, 0.0), 1.0), levels[2]])


def other_grips_ball(observation: np.ndarray) -> bool:
    """The other's closed hand is at the ball: it would hold it if its holder let go.

    The naive participant's test before it lets go of a ball it offers
    (``partners.human.other_has_hold_of``) and the hand-over's.
    """
    o = observation
    return bool(
        o[INDEX["other_grasp"]] > 0.5
        and abs(o[INDEX["other_hand_reach"]] - o[INDEX["ball_reach"]]) < 0.13
        and abs(o[INDEX["other_height"]] - o[INDEX["ball_height"]]) < 0.15
    )


def other_has_hold(observation: np.ndarray) -> bool:
    """I hold the ball and the other's closed hand is at it (:func:`other_grips_ball`)."""
    return bool(observation[INDEX["i_hold"]] > 0.5) and other_grips_ball(observation)


def hands_over(levels: np.ndarray, holding: bool, observation: np.ndarray) -> bool:
    """Whether a hand with the ball lets go now: it gives, and the other has hold.

    It gives if it decided holding the ball an action held out and closed
    (reach level at least :data:`ANCHOR_REACH_LEVEL`: in the relative frame
    at or beyond the other's hand; grasp above 0.5), as a person handing a
    ball over lets go when it is gripped. A ball just taken is not given back
    before the next decision, and one kept near the body is kept.

    Args:
        levels: (3,) the grid action decided (before any frame).
        holding: Whether the decision was taken holding the ball.
        observation: The seat's observation now.
    """
    gives = holding and levels[0] >= ANCHOR_REACH_LEVEL - 1e-9 and levels[2] > 0.5
    return bool(gives and other_has_hold(observation))

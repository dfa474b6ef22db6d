"""The agent's discrete action grid: 5 levels per posture dimension, 125 actions.

Action index ``i_reach * 25 + i_height * 5 + i_grasp`` names the target posture
``(LEVELS[i_reach], LEVELS[i_height], LEVELS[i_grasp])``.
"""

from __future__ import annotations

from typing import Final

import numpy as np

from cocreate_ma.agent import kernels as fx
from cocreate_ma.world.observation import INDEX

#: Posture levels of each dimension (reach, height, grasp).
LEVELS: Final[tuple[float, ...]] = (0.1, 0.3, 0.5, 0.7, 0.9)
#: Number of levels per dimension.
N_LEVELS: Final[int] = len(LEVELS)
#: Number of actions (postures on the grid).
N_ACTIONS: Final[int] = N_LEVELS**3


def action_grid() -> np.ndarray:
    """Return the (125, 3) target postures, row ``i`` being action ``i``."""
    lv = np.asarray(LEVELS)
    ir, ih, ig = np.meshgrid(lv, lv, lv, indexing="ij")
    return np.stack([ir.ravel(), ih.ravel(), ig.ravel()], axis=1)


def action_index(posture: np.ndarray) -> int:
    """Return the index of the grid action nearest to ``posture`` (shape (3,))."""
    steps = np.rint((np.asarray(posture, dtype=float) - LEVELS[0]) / (LEVELS[1] - LEVELS[0]))
    i = np.clip(steps, 0, N_LEVELS - 1).astype(int)
    return int(i[0] * N_LEVELS**2 + i[1] * N_LEVELS + i[2])


def action_kernel(bandwidth: float | None) -> np.ndarray:
    """Return the (125, 125) action kernel ``K[a, a']``, each column summing to 1.

    ``K[a, a']`` is how much of a sample taken with action ``a'`` counts for action
    ``a``: a Gaussian over the actions' grid postures with ``bandwidth`` in posture
    units, normalised over ``a`` so that every sample carries unit action mass.
    A bandwidth of 0 or ``None`` gives exact matching (the identity).

    Args:
        bandwidth: Standard deviation of the Gaussian, in posture units (one grid
            step is 0.2).
    """
    if not bandwidth:
        return np.eye(N_ACTIONS)
    g = action_grid()
    d2 = ((g[:, None, :] - g[None, :, :]) ** 2).sum(axis=2)
    k: np.ndarray = fx.exp(-0.5 * d2 / (bandwidth * bandwidth))
    k /= k.sum(axis=0, keepdims=True)
    return k


#: The relative frame's reach level that puts the hand at its anchor.
ANCHOR_REACH_LEVEL: Final[float] = 0.7
#: The relative frame's height level at the anchor's height.
ANCHOR_HEIGHT_LEVEL: Final[float] = 0.3


def anchor(observation: np.ndarray, grip_reach: float) -> tuple[float, float]:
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
    """
    o = observation
    if o[INDEX["i_hold"]] > 0.5:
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

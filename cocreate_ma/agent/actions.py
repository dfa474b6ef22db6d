"""The agent's discrete action grid: 5 levels per posture dimension, 125 actions.

Action index ``i_reach * 25 + i_height * 5 + i_grasp`` names the target posture
``(LEVELS[i_reach], LEVELS[i_height], LEVELS[i_grasp])``.
"""

from __future__ import annotations

from typing import Final

import numpy as np

from cocreate_ma.agent import kernels as fx
from cocreate_ma.players.frames import (
    ANCHOR_HEIGHT_LEVEL,
    ANCHOR_REACH_LEVEL,
    anchor,
    relative_posture,
)

__all__ = [
    "ANCHOR_HEIGHT_LEVEL",
    "ANCHOR_REACH_LEVEL",
    "LEVELS",
    "N_ACTIONS",
    "N_LEVELS",
    "action_grid",
    "action_index",
    "action_kernel",
    "anchor",
    "relative_posture",
]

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


def axis_kernel(bandwidth: float) -> np.ndarray:
    """Return the (5, 5) kernel of one posture axis, ``K1[l, l']``, each column summing to 1.

    The Gaussian of :func:`action_kernel` factorises over the grid's three
    axes: ``action_kernel(h)[a, b]`` is, up to rounding,
    ``K1[a1, b1] K1[a2, b2] K1[a3, b3]`` with ``K1 = axis_kernel(h)`` and
    ``a = 25 a1 + 5 a2 + a3``.
    """
    lv = np.asarray(LEVELS)
    k: np.ndarray = fx.exp(-0.5 * (lv[:, None] - lv[None, :]) ** 2 / (bandwidth * bandwidth))
    k /= k.sum(axis=0, keepdims=True)
    return k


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

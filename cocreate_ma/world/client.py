"""The pybullet client a world owns, and the camera that draws it.

Kept apart from :mod:`cocreate_ma.world.physics` so that the world's module
holds only the world's rules.
"""

from __future__ import annotations

import functools
import math
from typing import Any

import numpy as np
import pybullet

from cocreate_ma.world.config import WorldConfig

__all__ = ["Client", "side_view_image"]


class Client:
    """pybullet functions bound to one physics client.

    Like ``pybullet_utils.bullet_client.BulletClient``, but each bound function
    is made once and cached, because BulletClient builds a new partial on
    every attribute access, which costs more than a physics step here.
    """

    def __init__(self) -> None:
        self.id = int(pybullet.connect(pybullet.DIRECT))

    def __getattr__(self, name: str) -> Any:
        bound = functools.partial(getattr(pybullet, name), physicsClientId=self.id)
        setattr(self, name, bound)
        return bound


def side_view_image(p: Client, cfg: WorldConfig, width: int, height: int) -> np.ndarray:
    """An RGB side view of client ``p`` (looking along +y), shape (height, width, 3), uint8."""
    # A distant camera with a narrow field of view: close to an orthographic
    # side view, so the walls show as walls and not as boxes in depth.
    distance = 8.0
    view = p.computeViewMatrix(
        cameraEyePosition=[0, -distance, 0.5],
        cameraTargetPosition=[0, 0, 0.5],
        cameraUpVector=[0, 0, 1],
    )
    half_width = cfg.seat_distance_m + 0.15
    vertical = 2 * math.atan(half_width / distance * height / width)
    proj = p.computeProjectionMatrixFOV(
        fov=math.degrees(vertical), aspect=width / height, nearVal=1.0, farVal=20.0
    )
    _, _, rgba, _, _ = p.getCameraImage(
        width, height, view, proj, renderer=pybullet.ER_TINY_RENDERER
    )
    img: np.ndarray = np.asarray(rgba, dtype=np.uint8).reshape(height, width, 4)
    frame: np.ndarray = np.ascontiguousarray(img[:, :, :3])
    return frame

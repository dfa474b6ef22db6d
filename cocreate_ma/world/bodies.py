"""The world's bodies, built in a pybullet client: floor, walls, two hands and a ball.

The floor and the walls are static rigid bodies; the floor is flat or the
valley of two slabs that meet in the middle (one static body either way,
drawn as the slabs and colliding as the planes of their top faces); each
seat's body is a wall. The ball is one rigid sphere (maximal
coordinates, no joints): it moves in x-z and spins about y because nothing
ever pushes it out of that plane (every shape it touches is symmetric about
y = 0). A hand is kinematic: a massless fixed-base body whose base velocity
:class:`~cocreate_ma.world.physics.World` sets every control step; pybullet
moves it at that velocity, and it pushes the ball as an infinitely heavy body
would. Hands collide with neither the floor nor the walls nor each other,
only with the ball. Bodies are named ``"floor"``, ``"wall_0"``, ``"wall_1"``,
``"hand_0"``, ``"hand_1"`` and ``"ball"``; every shape is the body's base
(link -1).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pybullet

from cocreate_ma.world.config import WorldConfig

__all__ = [
    "COLOUR_BALL",
    "COLOUR_CLOSED",
    "COLOUR_HOLDING",
    "COLOUR_OPEN",
    "COLOUR_WALL",
    "build_ball",
    "build_hand",
    "build_static",
]

#: Hand colours as in the paper: yellow open, orange closed and empty, red holding.
COLOUR_OPEN = (1.0, 0.85, 0.1, 1.0)
COLOUR_CLOSED = (1.0, 0.5, 0.0, 1.0)
COLOUR_HOLDING = (0.9, 0.1, 0.1, 1.0)
COLOUR_BALL = (0.2, 0.4, 1.0, 1.0)
COLOUR_WALL = (0.6, 0.6, 0.6, 1.0)


def build_static(p: Any, cfg: WorldConfig) -> dict[str, int]:
    """Build the floor and the two walls in client ``p``; return their ids by name."""
    bodies: dict[str, int] = {}
    half_len = cfg.seat_distance_m + 0.5
    floor_rgba = [0.85, 0.85, 0.8, 1]
    if cfg.floor_slope_deg == 0:
        # Drawn as a slab; it collides as the plane of the slab's top face.
        floor_col = p.createCollisionShape(
            pybullet.GEOM_PLANE, planeNormal=[0, 0, 1], collisionFramePosition=[0, 0, 0.05]
        )
        floor_vis = p.createVisualShape(
            pybullet.GEOM_BOX, halfExtents=[half_len, 0.5, 0.05], rgbaColor=floor_rgba
        )
        bodies["floor"] = p.createMultiBody(
            0, floor_col, floor_vis, [0, 0, -0.05], useMaximalCoordinates=True
        )
    else:
        bodies["floor"] = _build_valley(p, cfg, half_len / 2, floor_rgba)
    wall_half = [0.05, 0.5, 0.75]
    wall_col = p.createCollisionShape(pybullet.GEOM_BOX, halfExtents=wall_half)
    wall_vis = p.createVisualShape(pybullet.GEOM_BOX, halfExtents=wall_half, rgbaColor=COLOUR_WALL)
    for seat, sign in ((0, -1.0), (1, 1.0)):
        x = sign * (cfg.seat_distance_m + wall_half[0])
        bodies[f"wall_{seat}"] = p.createMultiBody(
            0, wall_col, wall_vis, [x, 0, 0.75], useMaximalCoordinates=True
        )
    for name in ("floor", "wall_0", "wall_1"):
        p.changeDynamics(
            bodies[name],
            -1,
            restitution=cfg.restitution,
            lateralFriction=cfg.lateral_friction,
        )
    return bodies


def _build_valley(p: Any, cfg: WorldConfig, half_len: float, rgba: list[float]) -> int:
    """One static body: two slabs whose top faces meet in the middle (x = 0).

    A single base with a compound shape, so the floor is one body (link
    -1) to collision filters and dynamics alike. It is drawn as the two
    slabs and collides as the two planes of their top faces: the solid below
    a valley is the union of the half-spaces below its two planes, so the
    planes are the valley exactly, and a sphere meets a plane for a fraction
    of what it costs to meet a box.
    """
    theta = math.radians(cfg.floor_slope_deg)
    extents = [half_len, 0.5, 0.05]
    positions, orientations = [], []
    for side in (-1.0, 1.0):
        # The slab's top face runs from the middle up to the wall: its centre
        # is half a length along the face and half a thickness below it.
        along = np.array([side * math.cos(theta), math.sin(theta)]) * half_len
        normal = np.array([-side * math.sin(theta), math.cos(theta)])
        centre = along - extents[2] * normal
        positions.append([float(centre[0]), 0.0, float(centre[1])])
        orientations.append(pybullet.getQuaternionFromEuler([0.0, -side * theta, 0.0]))
    col = p.createCollisionShapeArray(
        shapeTypes=[pybullet.GEOM_PLANE] * 2,
        planeNormals=[
            [math.sin(theta), 0.0, math.cos(theta)],
            [-math.sin(theta), 0.0, math.cos(theta)],
        ],
    )
    vis = p.createVisualShapeArray(
        shapeTypes=[pybullet.GEOM_BOX] * 2,
        halfExtents=[extents] * 2,
        rgbaColors=[rgba] * 2,
        visualFramePositions=positions,
        visualFrameOrientations=orientations,
    )
    return int(p.createMultiBody(0, col, vis, [0, 0, 0], useMaximalCoordinates=True))


def build_hand(p: Any, cfg: WorldConfig, bodies: dict[str, int], seat: int, xz: np.ndarray) -> None:
    """Build ``seat``'s kinematic hand at world ``xz`` into ``bodies`` (after the static ones)."""
    col = p.createCollisionShape(pybullet.GEOM_SPHERE, radius=cfg.hand_radius_m)
    vis = p.createVisualShape(pybullet.GEOM_SPHERE, radius=cfg.hand_radius_m, rgbaColor=COLOUR_OPEN)
    hand = int(p.createMultiBody(0, col, vis, [float(xz[0]), 0.0, float(xz[1])]))
    bodies[f"hand_{seat}"] = hand
    for name in ("floor", "wall_0", "wall_1"):
        p.setCollisionFilterPair(hand, bodies[name], -1, -1, 0)
    if seat == 1:
        p.setCollisionFilterPair(bodies["hand_0"], hand, -1, -1, 0)


def build_ball(p: Any, cfg: WorldConfig, xz: np.ndarray) -> int:
    """Build the ball (a rigid sphere that never sleeps) with its centre at world ``xz``."""
    col = p.createCollisionShape(pybullet.GEOM_SPHERE, radius=cfg.ball_radius_m)
    vis = p.createVisualShape(pybullet.GEOM_SPHERE, radius=cfg.ball_radius_m, rgbaColor=COLOUR_BALL)
    ball = int(
        p.createMultiBody(
            cfg.ball_mass_kg,
            col,
            vis,
            [float(xz[0]), 0.0, float(xz[1])],
            useMaximalCoordinates=True,
        )
    )
    p.changeDynamics(
        ball,
        -1,
        restitution=cfg.restitution,
        lateralFriction=cfg.lateral_friction,
        rollingFriction=cfg.rolling_friction,
        linearDamping=0.0,
        angularDamping=0.0,
        # A ball rolling slowly down the valley must not fall asleep on the way.
        activationState=pybullet.ACTIVATION_STATE_DISABLE_SLEEPING,
    )
    return ball

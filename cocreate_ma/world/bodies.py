"""The world's bodies, built in a pybullet client: floor, walls, two hands and a ball.

Planar motion without a planar joint: every moving body is a multibody whose
fixed, massless base sits at the origin, with a prismatic x joint and a
prismatic z joint chained from it (the ball adds a revolute joint about y, so
it can really roll). The joint values *are* the world x and z, so
:class:`~cocreate_ma.world.physics.World` reads a body's state with one
``getJointStates`` call. The floor is flat or the valley of two slabs that
meet in the middle (one static body either way); each seat's body is a wall.
Hands collide with neither the floor nor the walls nor each other, only with
the ball. Bodies are named ``"floor"``, ``"wall_0"``, ``"wall_1"``,
``"hand_0"``, ``"hand_1"`` and ``"ball"``.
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
        floor_col = p.createCollisionShape(pybullet.GEOM_BOX, halfExtents=[half_len, 0.5, 0.05])
        floor_vis = p.createVisualShape(
            pybullet.GEOM_BOX, halfExtents=[half_len, 0.5, 0.05], rgbaColor=floor_rgba
        )
        bodies["floor"] = p.createMultiBody(0, floor_col, floor_vis, [0, 0, -0.05])
    else:
        bodies["floor"] = _build_valley(p, cfg, half_len / 2, floor_rgba)
    wall_half = [0.05, 0.5, 0.75]
    wall_col = p.createCollisionShape(pybullet.GEOM_BOX, halfExtents=wall_half)
    wall_vis = p.createVisualShape(pybullet.GEOM_BOX, halfExtents=wall_half, rgbaColor=COLOUR_WALL)
    for seat, sign in ((0, -1.0), (1, 1.0)):
        x = sign * (cfg.seat_distance_m + wall_half[0])
        bodies[f"wall_{seat}"] = p.createMultiBody(0, wall_col, wall_vis, [x, 0, 0.75])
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
    -1) to collision filters and dynamics alike.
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
        shapeTypes=[pybullet.GEOM_BOX] * 2,
        halfExtents=[extents] * 2,
        collisionFramePositions=positions,
        collisionFrameOrientations=orientations,
    )
    vis = p.createVisualShapeArray(
        shapeTypes=[pybullet.GEOM_BOX] * 2,
        halfExtents=[extents] * 2,
        rgbaColors=[rgba] * 2,
        visualFramePositions=positions,
        visualFrameOrientations=orientations,
    )
    return int(p.createMultiBody(0, col, vis, [0, 0, 0]))


def _planar_chain(p: Any, mass: float, col: int, vis: int, start: np.ndarray, spin: bool) -> int:
    """Create a body moving in x-z: prismatic x, prismatic z (and revolute y)."""
    n = 3 if spin else 2
    # Intermediate links carry a token mass so the tree is well-posed; the
    # last link carries the body.
    masses = [1e-4] * (n - 1) + [mass]
    cols = [-1] * (n - 1) + [col]
    viss = [-1] * (n - 1) + [vis]
    types = [pybullet.JOINT_PRISMATIC, pybullet.JOINT_PRISMATIC, pybullet.JOINT_REVOLUTE][:n]
    axes = [[1, 0, 0], [0, 0, 1], [0, 1, 0]][:n]
    body = p.createMultiBody(
        baseMass=0,
        basePosition=[0, 0, 0],
        linkMasses=masses,
        linkCollisionShapeIndices=cols,
        linkVisualShapeIndices=viss,
        linkPositions=[[0, 0, 0]] * n,
        linkOrientations=[[0, 0, 0, 1]] * n,
        linkInertialFramePositions=[[0, 0, 0]] * n,
        linkInertialFrameOrientations=[[0, 0, 0, 1]] * n,
        linkParentIndices=list(range(n)),
        linkJointTypes=types,
        linkJointAxis=axes,
    )
    for j in range(n):
        # Default joint motors would hold the body still: disable them.
        p.setJointMotorControl2(body, j, pybullet.VELOCITY_CONTROL, force=0)
        p.changeDynamics(body, j, linearDamping=0, angularDamping=0, jointDamping=0)
    p.resetJointState(body, 0, float(start[0]))
    p.resetJointState(body, 1, float(start[1]))
    return int(body)


def build_hand(p: Any, cfg: WorldConfig, bodies: dict[str, int], seat: int, xz: np.ndarray) -> None:
    """Build ``seat``'s hand at world ``xz`` into ``bodies`` (walls and floor, then hand 0)."""
    col = p.createCollisionShape(pybullet.GEOM_SPHERE, radius=cfg.hand_radius_m)
    vis = p.createVisualShape(pybullet.GEOM_SPHERE, radius=cfg.hand_radius_m, rgbaColor=COLOUR_OPEN)
    hand = _planar_chain(p, 1.0, col, vis, xz, spin=False)
    bodies[f"hand_{seat}"] = hand
    for name in ("floor", "wall_0", "wall_1"):
        p.setCollisionFilterPair(hand, bodies[name], 1, -1, 0)
    if seat == 1:
        p.setCollisionFilterPair(bodies["hand_0"], hand, 1, 1, 0)


def build_ball(p: Any, cfg: WorldConfig, xz: np.ndarray) -> int:
    """Build the ball with its centre at world ``xz``; return its id."""
    col = p.createCollisionShape(pybullet.GEOM_SPHERE, radius=cfg.ball_radius_m)
    vis = p.createVisualShape(pybullet.GEOM_SPHERE, radius=cfg.ball_radius_m, rgbaColor=COLOUR_BALL)
    ball = _planar_chain(p, cfg.ball_mass_kg, col, vis, xz, spin=True)
    p.changeDynamics(
        ball,
        2,
        restitution=cfg.restitution,
        lateralFriction=cfg.lateral_friction,
        rollingFriction=cfg.rolling_friction,
    )
    return ball

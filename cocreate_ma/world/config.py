"""Every physical parameter of the ball world, and its geometry (pure: no pybullet).

Kept apart from :mod:`cocreate_ma.world.physics` so that validating a scenario, or
reading a recorded world's geometry, never imports the physics engine. The
module docstring of :mod:`cocreate_ma.world.physics` describes the world itself.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from cocreate_ma.suggest import did_you_mean

#: Physics steps per control step at most: beyond it one step takes seconds.
MAX_SUBSTEPS = 500
#: A ball on the floor slower than this (m/s) is lying there (see
#: ``WorldConfig.floor_touch_margin_m``).
LYING_SPEED_M_S = 0.3


@dataclass(frozen=True)
class WorldConfig:
    """Every physical parameter of the world.

    Attributes:
        physics_hz: Physics steps per simulated second.
        control_hz: Control steps per simulated second; ``physics_hz`` must be
            a whole multiple of it.
        seat_distance_m: Distance of each seat's body (a wall) from the middle.
        reach_min_m: Hand distance from its own body at reach 0.
        reach_max_m: Hand distance from its own body at reach 1. Beyond
            ``seat_distance_m`` the two hands' ranges overlap in the middle.
        height_max_m: Hand height at height 1. Height 0 puts the hand at
            ``ball_radius_m``, so a hand at height 0 holds the ball on the floor.
        hand_radius_m: Radius of a hand (a sphere).
        ball_radius_m: Radius of the ball.
        ball_mass_kg: Mass of the ball.
        hand_speed_limit_per_s: Largest hand speed per posture dimension, in
            posture units (full range = 1) per second.
        hand_tau_s: Time constant of the approach to a target.
        grasp_rate_per_s: Rate of change of the grasp degree, units per second.
        touch_margin_m: Slack added to the contact distance for grasping.
        floor_touch_margin_m: The same slack for a ball lying on the floor
            (touching it and slower than :data:`LYING_SPEED_M_S`): a hand that
            closes near a lying ball scoops it up, as a person's does, while a
            ball in flight or rolling fast must be met by the hand itself.
            None: ``touch_margin_m`` (see :attr:`lying_touch_margin_m`).
        restitution: Restitution of ball, floor and walls.
        lateral_friction: Friction of ball and floor.
        rolling_friction: Rolling friction of the ball: low enough that a ball at
            rest on the valley's slope rolls to the middle, high enough that a
            rolled ball settles within a few seconds rather than rocking for long.
        floor_slope_deg: Slope of each half of the valley floor (0: flat).
        gravity_m_s2: Gravity along -z.
        solver_iterations: Constraint solver iterations per physics step
            (pybullet's default is 50). With a rigid ball and kinematic hands
            10 hold the grasp and the ball's contacts as well as more do, and
            cost a ninth less a substep than 20 in a session full of contacts.
    """

    physics_hz: int = 240
    control_hz: int = 20
    seat_distance_m: float = 1.0
    reach_min_m: float = 0.15
    reach_max_m: float = 1.1
    height_max_m: float = 0.85
    hand_radius_m: float = 0.04
    ball_radius_m: float = 0.05
    ball_mass_kg: float = 0.1
    hand_speed_limit_per_s: float = 2.0
    hand_tau_s: float = 0.1
    grasp_rate_per_s: float = 3.0
    touch_margin_m: float = 0.04
    floor_touch_margin_m: float | None = None
    restitution: float = 0.6
    lateral_friction: float = 0.6
    rolling_friction: float = 0.007
    floor_slope_deg: float = 5.0
    gravity_m_s2: float = 9.81
    solver_iterations: int = 10

    def __post_init__(self) -> None:
        """Validate rates and geometry; raise ValueError naming the field."""
        if self.control_hz <= 0 or self.physics_hz <= 0:
            raise ValueError(
                f"physics_hz and control_hz must be positive, got {self.physics_hz}, "
                f"{self.control_hz}"
            )
        if self.physics_hz % self.control_hz:
            raise ValueError(
                f"physics_hz ({self.physics_hz}) must be a whole multiple of "
                f"control_hz ({self.control_hz})"
            )
        if not 0 < self.reach_min_m < self.reach_max_m < 2 * self.seat_distance_m:
            raise ValueError(
                "need 0 < reach_min_m < reach_max_m < 2 * seat_distance_m, got "
                f"{self.reach_min_m}, {self.reach_max_m}, {self.seat_distance_m}"
            )
        if self.reach_max_m <= self.seat_distance_m:
            raise ValueError(
                f"reach_max_m ({self.reach_max_m}) must exceed seat_distance_m "
                f"({self.seat_distance_m}) so the hands' ranges overlap in the middle"
            )
        if self.height_max_m <= self.ball_radius_m:
            raise ValueError("height_max_m must exceed ball_radius_m")
        for name in ("hand_radius_m", "ball_radius_m", "ball_mass_kg", "hand_tau_s"):
            if getattr(self, name) <= 0:
                raise ValueError(f"{name} must be positive, got {getattr(self, name)}")
        if self.hand_speed_limit_per_s <= 0 or self.grasp_rate_per_s <= 0:
            raise ValueError("hand_speed_limit_per_s and grasp_rate_per_s must be positive")
        if not 0.0 <= self.floor_slope_deg <= 20.0:
            raise ValueError(f"floor_slope_deg must be in [0, 20], got {self.floor_slope_deg}")

    @property
    def lying_touch_margin_m(self) -> float:
        """The grasp slack for a lying ball: ``floor_touch_margin_m``, else ``touch_margin_m``."""
        m = self.floor_touch_margin_m
        return self.touch_margin_m if m is None else m

    @property
    def substeps(self) -> int:
        """Physics steps per control step."""
        return self.physics_hz // self.control_hz

    @property
    def control_dt_s(self) -> float:
        """Duration of one control step."""
        return 1.0 / self.control_hz

    @property
    def reach_range_m(self) -> float:
        """Length of one hand's reach range."""
        return self.reach_max_m - self.reach_min_m

    @property
    def height_range_m(self) -> float:
        """Length of one hand's height range."""
        return self.height_max_m - self.ball_radius_m

    @property
    def floor_gradient(self) -> float:
        """Rise of the floor per metre away from the middle."""
        return math.tan(math.radians(self.floor_slope_deg))

    def floor_z(self, x_m: float) -> float:
        """Height of the floor's surface at ``x_m``."""
        return abs(x_m) * self.floor_gradient

    def floor_dz_dx(self, x_m: float) -> float:
        """Slope of the floor's surface at ``x_m`` (rise per metre in +x)."""
        return math.copysign(self.floor_gradient, x_m) if x_m else 0.0

    def rest_z(self, x_m: float) -> float:
        """Height of a ball's centre resting on the floor at ``x_m`` (height 0).

        On the slope the centre of a touching ball is ``r / cos(slope)`` above
        the surface beneath it.
        """
        return self.floor_z(x_m) + self.ball_radius_m * math.sqrt(1.0 + self.floor_gradient**2)

    def hand_xz(self, seat: int, reach_height: np.ndarray) -> np.ndarray:
        """World (x, z) of a hand at ego-centric (reach, height)."""
        cfg = self
        sign = 1.0 if seat == 0 else -1.0
        x = sign * (-cfg.seat_distance_m + cfg.reach_min_m + reach_height[0] * cfg.reach_range_m)
        z = cfg.rest_z(x) + reach_height[1] * cfg.height_range_m
        return np.array([x, z])

    def ego_reach_height(self, seat: int, xz: np.ndarray) -> np.ndarray:
        """Ego-centric (reach, height) of a world point, seen from a seat."""
        cfg = self
        sign = 1.0 if seat == 0 else -1.0
        reach = (sign * xz[0] + cfg.seat_distance_m - cfg.reach_min_m) / cfg.reach_range_m
        height = (xz[1] - cfg.rest_z(float(xz[0]))) / cfg.height_range_m
        return np.array([reach, height])

    def grip_point(self, seat: int, hand_xz: np.ndarray) -> np.ndarray:
        """Where a held ball's centre sits: in front of the hand, toward the other."""
        cfg = self
        sign = 1.0 if seat == 0 else -1.0
        offset = np.array([sign * (cfg.hand_radius_m + cfg.ball_radius_m), 0.0])
        point: np.ndarray = np.asarray(hand_xz, dtype=float) + offset
        return point


#: Named worlds: the fields each sets on :class:`WorldConfig`'s defaults.
#:
#: - ``"paper"``: the world of the paper's reproduction (``WorldConfig()``):
#:   the hands' ranges overlap by 0.1 m in the middle, where the valley floor
#:   brings every lying ball, and a hand takes a ball it touches. From the
#:   middle, 1 of a seat's 25 reach × height grid postures takes a lying ball.
#: - ``"afford"``: a world that affords every game. Each hand reaches 0.3 m
#:   past the middle (``reach_max_m`` 1.3), so the rest point of the valley
#:   and a roll's path on the other's side lie well within both players'
#:   reach; the hands' heights span 0.6 m rather than 0.85 m, so the grid's
#:   lower two height levels are within a forearm of the floor; and a closed
#:   hand scoops up a ball lying within 0.2 m of touching it
#:   (``floor_touch_margin_m``). 7 of each seat's 25 grid postures take a
#:   lying ball, wherever a dropped ball comes to rest
#:   (:mod:`cocreate_ma.analysis.affordance`).
WORLD_PRESETS: dict[str, dict[str, Any]] = {
    "paper": {},
    "afford": {"reach_max_m": 1.3, "height_max_m": 0.6, "floor_touch_margin_m": 0.2},
}
#: The world a scenario or an env gets when it names none.
DEFAULT_WORLD = "paper"


def unknown_world(name: str) -> str:
    """Why ``name`` names no world (with the nearest and the known ones), or "" if it does."""
    if name == "default" or name in WORLD_PRESETS:
        return ""
    nearest = did_you_mean(name, WORLD_PRESETS)
    return f"{name!r} is not a named world{nearest} (named worlds: {', '.join(WORLD_PRESETS)})"


def world_preset(name: str = "default", **overrides: Any) -> WorldConfig:
    """The named world of :data:`WORLD_PRESETS`, with ``overrides`` of its fields.

    Args:
        name: A preset name, or ``"default"`` for :data:`DEFAULT_WORLD`.
        **overrides: :class:`WorldConfig` fields that replace the preset's.

    Raises:
        ValueError: An unknown name (naming the known ones), or a field the
            world's own checks refuse.
    """
    if reason := unknown_world(name):
        raise ValueError(reason)
    if name == "default":
        name = DEFAULT_WORLD
    return WorldConfig(**(WORLD_PRESETS[name] | overrides))

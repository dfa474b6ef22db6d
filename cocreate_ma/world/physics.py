"""The pybullet ball world in the sagittal plane.

One :class:`World` owns one pybullet client in DIRECT mode; nothing else in
the package calls pybullet but :mod:`cocreate_ma.world.bodies`, which builds
the bodies in it, and :mod:`cocreate_ma.world.client`, the client and its
camera. Bodies are looked up by name (``"floor"``, ``"wall_0"``,
``"wall_1"``, ``"hand_0"``, ``"hand_1"``, ``"ball"``).

Geometry (world frame, metres): x runs from seat 0 (left, body at
``-seat_distance_m``) to seat 1 (right, body at ``+seat_distance_m``); z is
up; nothing moves in y. Each seat's body is a wall the ball bounces off.

The floor is a shallow valley: two planes sloping down from each wall to
the middle at ``floor_slope_deg``, as two people sitting on the floor facing
each other make a hollow between them. A ball let go anywhere rolls down and
comes to rest in the middle, the one place both hands reach (their ranges
overlap only there); on a flat floor a dropped ball lies where it fell,
mostly within one hand's reach only.
The rolling friction is low enough for a resting ball to roll down that
slope. Heights are measured from the floor beneath the point: a hand at
height 0 is where the centre of a ball resting there would be (one radius
from the slope, ``rest_z``), and a ball at rest anywhere has height 0, so
"height 0 = floor" holds on the slope too. A ball held low in front of a
hand lies nearer the middle than the hand, where the floor is lower, so it
is a few millimetres above the floor. ``WorldConfig(floor_slope_deg=0,
rolling_friction=0.014)`` is a flat world.

Bodies (:mod:`cocreate_ma.world.bodies`): the ball is one rigid sphere, free
in x-z and spinning about y (nothing pushes it out of the plane); the floor
and walls are static. A hand is kinematic: at each control step its velocity
is set to ``clip((target - current) / tau, +-speed_limit)`` (which finishes
a full-range move well within one second, see :class:`WorldConfig`) and
pybullet moves it at that velocity through the substeps; it pushes the ball
as a body nothing can stop would. Two open hands that would both reach a
free ball within the step stop where they touch it instead of crushing it
(:func:`~cocreate_ma.world.reach.stop_at_a_pinched_ball`).

Grasp is a number in [0, 1] that ramps toward its target at
``grasp_rate_per_s``; above 0.5 the hand is closed. Grasp is checked at the
control rate: a closed empty hand that came within reach of the ball (centre
distance at most ``hand_radius + ball_radius + touch_margin``; for a ball
lying on the floor, ``floor_touch_margin_m`` instead) at any time
during the step just taken (both moving in straight lines,
:func:`~cocreate_ma.world.reach.closest_approach`) holds it, the nearer hand
if both did: a point-to-point constraint pins the ball in front of the hand.
Opening the hand removes the constraint, so the ball leaves with the hand's
velocity. A hand collides with the ball only while it is open and not
closing (grasp and its target both at most 0.5) and the ball is free: a
closed or closing hand never pushes a ball it would take, it takes it. So
while the ball is held it collides with neither hand (the other hand can
reach in to take it); an open hand's collision with a free ball comes back
once the two no longer overlap.
"""

from __future__ import annotations

import contextlib
import math
from collections.abc import Sequence
from typing import Any

import numpy as np
import pybullet

from cocreate_ma.world.bodies import (
    COLOUR_CLOSED,
    COLOUR_HOLDING,
    COLOUR_OPEN,
    build_ball,
    build_hand,
    build_static,
)
from cocreate_ma.world.client import Client, side_view_image
from cocreate_ma.world.config import LYING_SPEED_M_S, WorldConfig
from cocreate_ma.world.reach import closest_approach, hand_velocity, stop_at_a_pinched_ball
from cocreate_ma.world.state import WorldState, snapshot

__all__ = ["World", "WorldConfig"]

_COLOURS = {"holding": COLOUR_HOLDING, "closed": COLOUR_CLOSED, "open": COLOUR_OPEN}

#: The last state's numbers as floats, as in its arrays: ``[[x, z] of each
#: hand], [ball x, z], (ball vx, vz), ((reach, height) of each seat)``.
_Now = tuple[list[list[float]], list[float], tuple[float, float], tuple[tuple[float, float], ...]]


class World:
    """The ball world: one pybullet client, two hands, one ball.

    The client connects lazily on :meth:`reset` and is dropped from pickled
    and deep-copied state, so copies never share (and never disconnect) the
    original's physics server.

    Args:
        config: Physical parameters.
    """

    def __init__(self, config: WorldConfig | None = None) -> None:
        self.config = config or WorldConfig()
        self._client: Client | None = None
        self._last: WorldState | None = None
        self.bodies: dict[str, int] = {}
        # Plain floats: the control step reads them one by one.
        self._grasp = [0.0, 0.0]
        self._grasp_target = [0.0, 0.0]
        self._target = [[0.0, 0.0], [0.0, 0.0]]
        self._holder, self._constraint = -1, -1
        self._ball_hand_collides = [True, True]
        self._colour_state = ["", ""]
        self._t_s, self._steps = 0.0, 0
        self._step_start_x: tuple[float, float] | None = None
        self._reach = 0.0
        self._lying_reach = 0.0
        self._hand_vel = [[0.0, 0.0], [0.0, 0.0]]
        self._swept: tuple[float, ...] | None = None
        self._now: _Now | None = None  # the last state's numbers

    # ----------------------------------------------------------------- life cycle
    def __getstate__(self) -> dict[str, Any]:
        state = self.__dict__.copy()
        state["_client"] = None
        state["bodies"] = {}
        state["_last"] = None
        state["_now"] = None
        return state

    def __setstate__(self, state: dict[str, Any]) -> None:
        self.__dict__.update(state)

    @property
    def client(self) -> Client:
        """The pybullet client; connects (DIRECT mode) on first use."""
        if self._client is None:
            self._client = Client()
        return self._client

    @property
    def connected(self) -> bool:
        """Whether this world holds a physics client."""
        return self._client is not None

    def close(self) -> None:
        """Disconnect from the physics server (safe to call twice)."""
        if self._client is not None:
            with contextlib.suppress(pybullet.error):
                pybullet.disconnect(physicsClientId=self._client.id)
            self._client = None
            self.bodies = {}

    def reset(self, postures: np.ndarray, ball_holder: int, ball_pos_m: np.ndarray) -> None:
        """Rebuild the world from scratch in a fully specified state.

        Args:
            postures: Initial (reach, height, grasp) of each seat, shape (2, 3).
            ball_holder: Seat that starts holding the ball, or -1 for a free ball.
            ball_pos_m: Initial ball centre (x, z) when no seat holds it.
        """
        cfg = self.config
        p = self.client
        p.resetSimulation()
        p.setGravity(0, 0, -cfg.gravity_m_s2)
        p.setTimeStep(1.0 / cfg.physics_hz)
        p.setPhysicsEngineParameter(
            numSubSteps=0,
            numSolverIterations=cfg.solver_iterations,
            deterministicOverlappingPairs=1,
        )
        self.bodies = build_static(p, cfg)
        postures = np.clip(np.asarray(postures, dtype=float), 0.0, 1.0)
        for seat in (0, 1):
            build_hand(p, cfg, self.bodies, seat, cfg.hand_xz(seat, postures[seat, :2]))
        self._grasp = postures[:, 2].tolist()
        self._grasp_target = list(self._grasp)
        self._target = postures[:, :2].tolist()
        self._holder = -1
        self._constraint = -1
        self._ball_hand_collides = [True, True]
        self._colour_state = ["", ""]
        self._t_s, self._steps = 0.0, 0
        self._last, self._now = None, None
        self._reach = cfg.hand_radius_m + cfg.ball_radius_m + cfg.touch_margin_m
        self._lying_reach = cfg.hand_radius_m + cfg.ball_radius_m + cfg.lying_touch_margin_m
        self._swept, self._step_start_x = None, None
        self._hand_vel = [[0.0, 0.0], [0.0, 0.0]]
        # The control step's constants, read once: a property costs as much as the sum it does.
        self._dt = dt = cfg.control_dt_s
        self._gain = 1.0 / max(cfg.hand_tau_s, dt)
        self._ranges = (cfg.reach_range_m, cfg.height_range_m)
        self._substeps = range(cfg.substeps)
        self._touch = cfg.hand_radius_m + cfg.ball_radius_m
        self._clear = cfg.hand_radius_m + cfg.ball_radius_m + 0.005  # hand and ball apart
        if ball_holder in (0, 1):
            start = cfg.grip_point(ball_holder, cfg.hand_xz(ball_holder, postures[ball_holder]))
        else:
            start = np.asarray(ball_pos_m, dtype=float)
        self.bodies["ball"] = build_ball(p, cfg, start)
        self._hand_ids = (self.bodies["hand_0"], self.bodies["hand_1"])
        self._ball_id = self.bodies["ball"]
        self._gradient = cfg.floor_gradient
        # A resting ball's centre above the floor beneath it (see WorldConfig.rest_z).
        self._rest_lift = cfg.ball_radius_m * math.sqrt(1.0 + self._gradient**2)
        if ball_holder in (0, 1):
            self._grasp[ball_holder] = max(self._grasp[ball_holder], 0.8)
            self._grasp_target[ball_holder] = self._grasp[ball_holder]
            self._attach(ball_holder)
        self._update_collisions(None, 0.0, 0.0)  # a closed hand never collides
        self._update_colours()
        self.state()

    # ----------------------------------------------------------------- control
    def set_targets(self, postures: np.ndarray | Sequence[Sequence[float]]) -> None:
        """Set both seats' target postures, shape (2, 3), values in [0, 1]."""
        # Unpacked, not through an array: the env gives two lists every step.
        (r0, h0, g0), (r1, h1, g1) = postures
        self._target = [[float(r0), float(h0)], [float(r1), float(h1)]]
        self._grasp_target = [float(g0), float(g1)]

    def step(self) -> WorldState:
        """Advance one control step: grasp logic, hand velocities, physics substeps."""
        cfg, p = self.config, self.client
        dt = self._dt
        hands, ball, _, posture = self._read()[1] if self._now is None else self._now
        target = self._target
        self._step_start_x = (hands[0][0], hands[1][0])
        step_g = cfg.grasp_rate_per_s * dt
        grasp, grasp_target = self._grasp, self._grasp_target
        for seat in (0, 1):
            change = grasp_target[seat] - grasp[seat]
            grasp[seat] += min(max(change, -step_g), step_g)
        self._update_grasp(hands, ball[0], ball[1])
        rates = (self._gain, cfg.hand_speed_limit_per_s)
        vels = [
            hand_velocity(
                s, hands[s][0], posture[s], target[s], self._ranges, rates, self._gradient, dt
            )
            for s in (0, 1)
        ]
        collides = self._ball_hand_collides
        if self._holder < 0 and collides[0] and collides[1]:
            stop_at_a_pinched_ball(hands, ball, vels, self._touch, dt)
        (vx0, vz0), (vx1, vz1) = vels
        p.resetBaseVelocity(self._hand_ids[0], [vx0, 0.0, vz0])
        p.resetBaseVelocity(self._hand_ids[1], [vx1, 0.0, vz1])
        self._hand_vel = vels  # a kinematic hand keeps the velocity it is given
        step = p.stepSimulation
        for _ in self._substeps:
            step()
        self._steps += 1
        self._t_s = self._steps / cfg.control_hz  # not a running sum: no drift
        return self.state()

    def _update_grasp(self, hands: list[list[float]], bx: float, bz: float) -> None:
        closed = (self._grasp[0] > 0.5, self._grasp[1] > 0.5)
        if self._holder >= 0 and not closed[self._holder]:
            self._detach()
        if self._holder < 0 and (closed[0] or closed[1]):
            # Nearest over the step just taken: a ball that passed through a
            # closed hand's reach between two control steps is taken too.
            near = [math.hypot(hands[s][0] - bx, hands[s][1] - bz) for s in (0, 1)]
            if (w := self._swept) is not None:  # hand_0, hand_1, ball at the step's start
                near = [
                    closest_approach(
                        (w[2 * s] - w[4], w[2 * s + 1] - w[5]),
                        (hands[s][0] - bx, hands[s][1] - bz),
                    )
                    for s in (0, 1)
                ]
            reach = self._reach
            if self._lying_reach != reach and self._ball_lying(bx, bz):
                reach = self._lying_reach  # a lying ball is scooped up from further
            # The nearer hand takes a ball that both could take.
            for seat in sorted((0, 1), key=lambda s: near[s]):
                if closed[seat] and near[seat] <= reach:
                    self._attach(seat)
                    break
        self._update_collisions(hands, bx, bz)
        self._update_colours()
        self._swept = (hands[0][0], hands[0][1], hands[1][0], hands[1][1], bx, bz)

    def _ball_lying(self, bx: float, bz: float) -> bool:
        """The ball touches the floor and moves slower than ``LYING_SPEED_M_S``."""
        if bz > abs(bx) * self._gradient + self._rest_lift + 0.002 or self._now is None:
            return False
        vx, vz = self._now[2]
        return math.hypot(vx, vz) < LYING_SPEED_M_S

    def _attach(self, seat: int) -> None:
        cfg, p = self.config, self.client
        sign = 1.0 if seat == 0 else -1.0
        offset = [sign * (cfg.hand_radius_m + cfg.ball_radius_m), 0.0, 0.0]
        for s in (0, 1):
            self._set_collides(s, False)
        self._constraint = p.createConstraint(
            self._hand_ids[seat],
            -1,
            self._ball_id,
            -1,
            pybullet.JOINT_POINT2POINT,
            [0, 0, 0],
            offset,
            [0, 0, 0],
        )
        p.changeConstraint(self._constraint, maxForce=60.0)
        self._holder = seat

    def _detach(self) -> None:
        if self._constraint >= 0:
            self.client.removeConstraint(self._constraint)
        self._constraint = -1
        self._holder = -1

    def _update_collisions(self, hands: list[list[float]] | None, bx: float, bz: float) -> None:
        """An open hand collides with a free ball once the two no longer overlap; no other does.

        ``hands`` None: as if both hands were far from the ball.
        """
        free, collides = self._holder < 0, self._ball_hand_collides
        for s in (0, 1):
            # Open, and not closing: a closing hand never pushes a ball it would take.
            if not (free and self._grasp[s] <= 0.5 and self._grasp_target[s] <= 0.5):
                if collides[s]:
                    self._set_collides(s, False)
            elif not collides[s] and (
                hands is None or math.hypot(hands[s][0] - bx, hands[s][1] - bz) > self._clear
            ):
                self._set_collides(s, True)

    def _set_collides(self, seat: int, on: bool) -> None:
        if self._ball_hand_collides[seat] != on:
            self.client.setCollisionFilterPair(self._hand_ids[seat], self._ball_id, -1, -1, int(on))
            self._ball_hand_collides[seat] = on

    def _update_colours(self) -> None:
        for seat in (0, 1):
            closed = self._grasp[seat] > 0.5
            name = "holding" if self._holder == seat else "closed" if closed else "open"
            if self._colour_state[seat] != name:
                self.client.changeVisualShape(self._hand_ids[seat], -1, rgbaColor=_COLOURS[name])
                self._colour_state[seat] = name

    # ----------------------------------------------------------------- state
    def state(self) -> WorldState:
        """Read a snapshot of the world now (and keep it for the next step)."""
        return self._read()[0]

    def _read(self) -> tuple[WorldState, _Now]:
        cfg, cid = self.config, self.client.id
        # The client's id passed positionally: a keyword costs a dict per call.
        position = pybullet.getBasePositionAndOrientation
        (hx0, _, hz0), _ = position(self._hand_ids[0], cid)
        (hx1, _, hz1), _ = position(self._hand_ids[1], cid)
        (hvx0, hvz0), (hvx1, hvz1) = self._hand_vel
        (bx, _, bz), _ = position(self._ball_id, cid)
        (bvx, _, bvz), (_, spin, _) = pybullet.getBaseVelocity(self._ball_id, cid)
        d, r0, rr, hr = cfg.seat_distance_m, cfg.reach_min_m, cfg.reach_range_m, cfg.height_range_m
        g, lift = self._gradient, self._rest_lift
        grasp = self._grasp
        if (start := self._step_start_x) is not None:
            # The floor's rise under each hand over the step just taken: exact
            # across the crease in the middle.
            rise0 = (abs(hx0) * g - abs(start[0]) * g) * cfg.control_hz
            rise1 = (abs(hx1) * g - abs(start[1]) * g) * cfg.control_hz
        else:
            rise0, rise1 = cfg.floor_dz_dx(hx0) * hvx0, cfg.floor_dz_dx(hx1) * hvx1
        reach0, height0 = (hx0 + d - r0) / rr, (hz0 - (abs(hx0) * g + lift)) / hr
        reach1, height1 = (-hx1 + d - r0) / rr, (hz1 - (abs(hx1) * g + lift)) / hr
        # One array holds every field (contiguous views into it): creating
        # arrays costs more here than the arithmetic.
        v = np.array(
            [
                *(hx0, hz0, hx1, hz1),
                *(hvx0, hvz0, hvx1, hvz1),
                *(hvx0 / rr, (hvz0 - rise0) / hr, -(hvx1 / rr), (hvz1 - rise1) / hr),
                *(bx, bz, bvx, bvz),
                *(reach0, height0, grasp[0], reach1, height1, grasp[1]),
            ]
        )
        pairs = v[0:12].reshape(3, 2, 2)  # hand positions, velocities, posture rates
        self._last = state = snapshot(
            t_s=self._t_s,
            hand_pos_m=pairs[0],
            hand_vel_m_s=pairs[1],
            posture=v[16:22].reshape(2, 3),
            posture_vel=pairs[2],
            ball_pos_m=v[12:14],
            ball_vel_m_s=v[14:16],
            ball_spin_rad_s=float(spin),
            holder=self._holder,
            # Touching the floor: within 2 mm of a ball resting there.
            ball_on_floor=bool(bz <= abs(bx) * g + lift + 0.002),
        )
        hands, postures = [[hx0, hz0], [hx1, hz1]], ((reach0, height0), (reach1, height1))
        self._now = now = (hands, [bx, bz], (bvx, bvz), postures)
        return state, now

    # ----------------------------------------------------------------- rendering
    def render(self, width: int = 320, height: int = 240) -> np.ndarray:
        """Return an RGB side view (looking along +y), shape (height, width, 3), uint8."""
        return side_view_image(self.client, self.config, width, height)

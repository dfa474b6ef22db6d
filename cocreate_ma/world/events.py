"""Physics state -> timestamped symbolic events."""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable
from dataclasses import dataclass

from cocreate_ma.world.state import WorldState

#: Every event kind the detector emits.
KINDS = (
    "grasp",
    "release",
    "cross",
    "land",
    "bounce",
    "roll_start",
    "roll_stop",
    "extend_start",
    "extend_stop",
    "retract_start",
    "retract_stop",
    "turn",
    "stop",
)


@dataclass(frozen=True)
class Event:
    """One symbolic event.

    Attributes:
        t_s: Simulated time of the control step at which it was detected.
        kind: One of :data:`KINDS`.
        subject: What the event is about: ``"ball"`` or a hand, ``"seat_0"`` /
            ``"seat_1"``.
        seat: The seat involved: the hand's seat; for ``grasp`` / ``release``
            the seat that grasped or released; for ``cross`` the seat the ball
            moves toward; ``None`` for ball events that involve no seat.
        x_m: World x of the subject (seat 0 on the left, negative x).
        z_m: World height of the subject.
        vx_m_s: World x velocity of the subject.
        vz_m_s: World z velocity of the subject.
    """

    t_s: float
    kind: str
    subject: str
    seat: int | None
    x_m: float
    z_m: float
    vx_m_s: float = 0.0
    vz_m_s: float = 0.0


@dataclass(frozen=True)
class EventConfig:
    """Thresholds of the event detector.

    Motion uses hysteresis: a subject starts moving above ``*_on`` and stops
    below ``*_off``, so noise around one threshold does not chatter.

    Attributes:
        hand_on_m_s: Hand speed above which it moves.
        hand_off_m_s: Hand speed below which it has stopped.
        extend_on_per_s: Reach rate (posture units/s) above which a hand
            extends (below minus it, retracts).
        extend_off_per_s: Reach rate below which extending (retracting) ends.
        ball_on_m_s: Ball speed above which it moves (rolls, when on the floor).
        ball_off_m_s: Ball speed below which it has stopped.
        turn_cos: A moving subject turns when the cosine between its velocity
            and its previous moving velocity falls below this (0: more than 90°).
        bounce_zone_m: A free ball whose vertical velocity flips from down to up
            with its centre below this height bounced on the floor between
            two samples.
        flip_m_s: Smallest vertical speed on either side of such a flip.
        cross_deadband_m: The ball changes side once it is this far past x = 0.
    """

    hand_on_m_s: float = 0.1
    hand_off_m_s: float = 0.05
    extend_on_per_s: float = 0.15
    extend_off_per_s: float = 0.08
    ball_on_m_s: float = 0.1
    ball_off_m_s: float = 0.05
    turn_cos: float = 0.0
    bounce_zone_m: float = 0.15
    flip_m_s: float = 0.05
    cross_deadband_m: float = 0.01


class _Motion:
    """Moving / stopped state of one subject, with turn detection."""

    def __init__(self, on: float, off: float, turn_cos: float) -> None:
        self.on, self.off, self.turn_cos = on, off, turn_cos
        self.moving = False
        self.direction: tuple[float, float] | None = None

    def update(self, vx: float, vz: float) -> str | None:
        speed = math.hypot(vx, vz)
        if self.moving and speed < self.off:
            self.moving = False
            self.direction = None
            return "stop"
        if speed < (self.off if self.moving else self.on):
            return None
        unit = (vx / speed, vz / speed)
        previous, self.direction = self.direction, unit
        self.moving = True
        if previous is not None and unit[0] * previous[0] + unit[1] * previous[1] < self.turn_cos:
            return "turn"
        return None


class EventDetector:
    """Turns a sequence of :class:`~cocreate_ma.world.state.WorldState` into events.

    Pure and deterministic: the same states give the same events, online (the
    env calls :meth:`update` every control step) or offline from a recorded
    trajectory. Time resolution is one control step.

    Events, per step, in this order:

    - ``release`` / ``grasp``: the holder changed (a hand-over is a release by
      one seat and a grasp by the other in the same step).
    - ``cross``: the ball passed the middle (x = 0); ``seat`` is the side it
      moves into.
    - ``land``: a free ball that was in the air touches the floor (or bounced
      between two samples); ``bounce``: a free ball leaves the floor upward.
    - ``roll_start`` / ``roll_stop``: a free ball on the floor starts / stops
      moving horizontally.
    - ``extend_start`` / ``extend_stop`` / ``retract_start`` /
      ``retract_stop``: a hand's reach rate crosses the thresholds.
    - ``turn`` / ``stop``: a hand or the ball reverses direction (see
      ``turn_cos``) or stops.

    Args:
        config: Thresholds.
    """

    def __init__(self, config: EventConfig | None = None) -> None:
        self.config = config or EventConfig()
        self.reset(None)

    def reset(self, state: WorldState | None) -> None:
        """Forget everything; take ``state`` as the starting state."""
        c = self.config
        self._prev = state
        self._hands = [_Motion(c.hand_on_m_s, c.hand_off_m_s, c.turn_cos) for _ in (0, 1)]
        self._ball = _Motion(c.ball_on_m_s, c.ball_off_m_s, c.turn_cos)
        self._extending = [False, False]
        self._retracting = [False, False]
        self._rolling = False
        self._airborne = state is not None and not state.ball_on_floor and state.holder < 0
        # A ball starting in the dead band (e.g. exactly in the middle) is on
        # nobody's side yet: its first move to either side is a crossing.
        x0 = 0.0 if state is None else float(state.ball_pos_m[0])
        band = self.config.cross_deadband_m
        self._side: int | None = None if abs(x0) <= band else (0 if x0 < 0 else 1)

    def update(self, state: WorldState) -> list[Event]:
        """Return the events between the previous state and ``state``."""
        prev, self._prev = self._prev, state
        if prev is None:
            self.reset(state)
            return []
        out: list[Event] = []
        t = state.t_s
        (bx, bz), (bvx, bvz) = state.ball_pos_m.tolist(), state.ball_vel_m_s.tolist()

        def ball(kind: str, seat: int | None) -> None:
            out.append(Event(t, kind, "ball", seat, bx, bz, bvx, bvz))

        if prev.holder != state.holder:
            if prev.holder >= 0:
                ball("release", prev.holder)
            if state.holder >= 0:
                ball("grasp", state.holder)
        side, band = self._side, self.config.cross_deadband_m
        if bx > band:
            side = 1
        elif bx < -band:
            side = 0
        if side != self._side:
            self._side = side
            ball("cross", side)
        self._ball_floor(prev, state, bvx, bvz, ball)
        hands, hand_vel = state.hand_pos_m.tolist(), state.hand_vel_m_s.tolist()
        (rate0, _), (rate1, _) = state.posture_vel.tolist()
        self._hand(0, t, hands[0], hand_vel[0], rate0, out)
        self._hand(1, t, hands[1], hand_vel[1], rate1, out)
        kind = self._ball.update(bvx, bvz)
        if kind:
            ball(kind, None)
        return out

    def _ball_floor(
        self,
        prev: WorldState,
        state: WorldState,
        bvx: float,
        bvz: float,
        ball: Callable[[str, int | None], None],
    ) -> None:
        c = self.config
        free = state.holder < 0 and prev.holder < 0
        if not free:
            self._airborne = not state.ball_on_floor
            if self._rolling:
                self._rolling = False
                ball("roll_stop", None)
            return
        flipped = (
            float(prev.ball_vel_m_s[1]) < -c.flip_m_s
            and bvz > c.flip_m_s
            and float(state.ball_pos_m[1]) < c.bounce_zone_m
        )
        if self._airborne and (state.ball_on_floor or flipped):
            self._airborne = False
            ball("land", None)
        if not self._airborne and not state.ball_on_floor:
            self._airborne = True
            if bvz > c.flip_m_s:
                ball("bounce", None)
        rolls = state.ball_on_floor and abs(bvx) >= (
            c.ball_off_m_s if self._rolling else c.ball_on_m_s
        )
        if rolls != self._rolling:
            self._rolling = rolls
            ball("roll_start" if rolls else "roll_stop", None)

    def _hand(
        self,
        seat: int,
        t_s: float,
        xz: list[float],
        vel: list[float],
        rate: float,
        out: list[Event],
    ) -> None:
        c = self.config
        was_extending, was_retracting = self._extending[seat], self._retracting[seat]
        extending = rate >= (c.extend_off_per_s if was_extending else c.extend_on_per_s)
        retracting = -rate >= (c.extend_off_per_s if was_retracting else c.extend_on_per_s)
        kinds = []
        if extending != was_extending or retracting != was_retracting:
            self._extending[seat], self._retracting[seat] = extending, retracting
            if was_extending and not extending:
                kinds.append("extend_stop")
            if was_retracting and not retracting:
                kinds.append("retract_stop")
            if extending and not was_extending:
                kinds.append("extend_start")
            if retracting and not was_retracting:
                kinds.append("retract_start")
        vx, vz = vel
        if kind := self._hands[seat].update(vx, vz):
            kinds.append(kind)
        if kinds:
            x, z = xz
            out += [Event(t_s, k, f"seat_{seat}", seat, x, z, vx, vz) for k in kinds]


def detect_events(states: Iterable[WorldState], config: EventConfig | None = None) -> list[Event]:
    """Run a detector over a whole sequence of states (offline use)."""
    detector = EventDetector(config)
    events: list[Event] = []
    for state in states:
        events.extend(detector.update(state))
    return events

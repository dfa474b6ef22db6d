"""Human timing for partner models: reaction delays, motor noise, lapses.

A human-modelled partner is a set of *responses*: given what it sees (its own
ego-centric observation), it chooses a mode ("take", "offer", "rest", ...),
and each mode has a target posture that may track what it sees.
:class:`HumanLikePartner` wraps such a response rule in the timing of a
person at a game pad:

- **Perception lag**: the rule sees the observation of ``perception_lag_s``
  ago, not the current one.
- **Reaction delay**: a change of mode takes effect only after a reaction
  time drawn from a log-normal distribution (median ``reaction_median_s``,
  shape ``reaction_sigma``), and only if the rule still wants it by then.
- **Motor noise**: every new mode adds a Gaussian offset (sd
  ``motor_noise``) to the reach and height of its targets, as an analog
  stick is never pushed to exactly the same place twice; a quarter of it in
  sight-guided modes (going for the ball).
- **Lapses of attention**: at ``lapse_rate_per_s`` the partner stops
  attending for an exponential time with mean ``lapse_mean_s``; it keeps its
  last target meanwhile.
- **Grasp as a button**: the grasp target is 0.8 (pressed) or 0.2 (released),
  as in the paper's game pad; the env ramps toward it.

The response rules only react to what the other player did (it offered the
ball, it extended its hand, the ball it released arrived): none of them
performs a game by itself.
"""

from __future__ import annotations

import math
from collections import deque
from typing import Any

import numpy as np

from cocreate_ma.agent import kernels as fx
from cocreate_ma.players.contracts import Decision, Step
from cocreate_ma.players.frames import other_grips_ball
from cocreate_ma.world.config import WorldConfig
from cocreate_ma.world.observation import DEFAULT_GEOMETRY, Geometry, View

#: Grasp targets of the game pad's button.
PRESSED, RELEASED = 0.8, 0.2
#: Where a held ball sits in front of its hand, in reach units (hand radius +
#: ball radius over the reach range, for the default world).
#: Distance (reach / height units) at which a hand "is at" a target.
NEAR = 0.08
#: A hand going for the ball stops this much short of it (within the touch margin).
APPROACH_GAP = 0.01
#: ... and presses the button once it is this close to where it is going.
CLOSE_WITHIN = 0.25
#: A hand slower than this (posture units per second) holds still.
STILL_SPEED = 0.3
#: Motor noise scale in sight-guided modes.
PRECISE_NOISE = 0.25


class HumanLikePartner:
    """Base: a response rule with human timing; subclasses implement choose and target.

    Args:
        reaction_median_s: Median reaction time to a change of situation.
        reaction_sigma: Log-normal shape of the reaction time.
        perception_lag_s: Age of the observation the response rule sees.
        motor_noise: Sd of the offset added to reach and height targets.
        lapse_rate_per_s: Rate of attention lapses.
        lapse_mean_s: Mean duration of a lapse.
        rest: Resting posture (reach, height), where the hand waits.
    """

    #: Info keys this player reports as numbers (trajectory columns).
    info_fields: tuple[str, ...] = ("lapse",)
    #: Modes guided by sight (going for the ball): motor noise is scaled down,
    #: since a person homes in on a ball rather than pushing the stick blind.
    precise_modes: frozenset[str] = frozenset({"take", "fetch"})

    def __init__(
        self,
        reaction_median_s: float = 0.35,
        reaction_sigma: float = 0.3,
        perception_lag_s: float = 0.1,
        motor_noise: float = 0.03,
        lapse_rate_per_s: float = 0.02,
        lapse_mean_s: float = 1.5,
        rest: tuple[float, float] = (0.3, 0.5),
    ) -> None:
        checks = {
            "reaction_median_s": reaction_median_s > 0,
            "reaction_sigma": reaction_sigma >= 0,
            "perception_lag_s": perception_lag_s >= 0,
            "motor_noise": motor_noise >= 0,
            "lapse_rate_per_s": lapse_rate_per_s >= 0,
            "lapse_mean_s": lapse_mean_s > 0,
        }
        for name, ok in checks.items():
            if not ok:
                raise ValueError(f"{type(self).__name__}: {name} out of range: {locals()[name]}")
        if len(rest) != 2 or not all(0 <= float(v) <= 1 for v in rest):
            raise ValueError(f"{type(self).__name__}: rest must be two numbers in [0, 1]: {rest}")
        self.reaction_median_s = float(reaction_median_s)
        self.reaction_sigma = float(reaction_sigma)
        self.perception_lag_s = float(perception_lag_s)
        self.motor_noise = float(motor_noise)
        self.lapse_rate_per_s = float(lapse_rate_per_s)
        self.lapse_mean_s = float(lapse_mean_s)
        self.rest = (float(rest[0]), float(rest[1]))
        self.geometry: Geometry = DEFAULT_GEOMETRY
        self.reset(None)

    # ------------------------------------------------------------ Player API
    def use_world(self, config: WorldConfig) -> None:
        """Aim in this world: its landmarks and reach (the default world's until called)."""
        self.geometry = Geometry.of(config)

    def reset(self, seed: int | np.random.SeedSequence | None = None) -> None:
        """Start a session: fresh randomness, resting, attentive."""
        self.rng = np.random.default_rng(seed)
        self.t_s = 0.0
        self._dt_s = 0.05
        self.mode = "rest"
        self._pending: tuple[str, float] | None = None
        self._offset = [0.0, 0.0]  # plain floats: read every step
        self._lapse_until = -1.0
        self._history: deque[tuple[float, np.ndarray]] = deque()
        self._target = np.array([*self.rest, RELEASED])
        self.memory: dict[str, Any] = {}
        self._first = True
        self._decays: dict[float, float] = {}

    def act(self, observation: np.ndarray) -> Decision:
        """Target posture for the coming step, from the (lagged) observation."""
        self._history.append((self.t_s, np.asarray(observation, dtype=float)))
        while len(self._history) > 1 and self._history[1][0] <= self.t_s - self.perception_lag_s:
            self._history.popleft()
        lapse = self._in_lapse()
        if not lapse:
            view = View(self._history[0][1], self.geometry)
            wanted = self.choose(view)
            if self._first:  # the situation at the start needs no reaction
                self.mode, self._first = wanted, False
            self._switch(wanted)
            scale = PRECISE_NOISE if self.mode in self.precise_modes else 1.0
            self._target = self._noisy(self.target(self.mode, view), scale)
        return Decision(action=self._target.copy(), info={"mode": self.mode, "lapse": float(lapse)})

    def observe(self, step: Step) -> None:
        """Advance the partner's clock."""
        if step.t_s > self.t_s:
            self._dt_s = step.t_s - self.t_s
        self.t_s = step.t_s

    # ------------------------------------------------------------ for subclasses
    def choose(self, view: View) -> str:
        """The mode the situation calls for (it takes effect after a reaction time)."""
        raise NotImplementedError

    def target(self, mode: str, view: View) -> tuple[float, float, float]:
        """The target posture of ``mode`` in the situation seen."""
        raise NotImplementedError

    def target_of_common(self, mode: str, view: View) -> tuple[float, float, float]:
        """Targets of the modes the ball partners share.

        ``take`` / ``fetch``: go for the ball; ``offer``: hold it out and let
        go once the other has it; ``hold``: keep it at rest; anything else:
        rest with the hand open.
        """
        if mode in ("take", "fetch"):
            return take(view)
        if mode == "offer":
            return offer(view)
        if mode == "hold":
            return (*self.rest, PRESSED)
        return (*self.rest, RELEASED)

    def wants_fetch(self, view: View, after_s: float) -> bool:
        """A dropped ball has lain still within reach for ``after_s`` (or I am fetching it)."""
        reachable = ball_resting(view) and within_reach(view, *grip_target(view))
        waited = self.since("resting", reachable) >= after_s
        return waited or (reachable and self.mode == "fetch")

    def since(self, key: str, active: bool) -> float:
        """Seconds for which ``active`` has been true (0 when it is false).

        Keeps one start time per ``key`` in :attr:`memory`.
        """
        if not active:
            self.memory.pop(key, None)
            return 0.0
        start = self.memory.setdefault(key, self.t_s)
        return self.t_s - float(start)

    def decay(self, exponent: float) -> float:
        """``fx.exp(exponent)``, remembered for the last few exponents.

        The partners' per-step decays have the same exponent step after
        step (a rate times the control step); the exponential cost more
        than the rest of a step's timing.
        """
        factor = self._decays.get(exponent)
        if factor is None:
            if len(self._decays) >= 8:
                self._decays.clear()
            factor = self._decays[exponent] = fx.exp(exponent)
        return factor

    # ------------------------------------------------------------ timing
    def _in_lapse(self) -> bool:
        if self.t_s < self._lapse_until:
            return True
        p_lapse = 1.0 - self.decay(-self.lapse_rate_per_s * self._dt_s)
        if self.lapse_rate_per_s > 0 and self.rng.random() < p_lapse:
            self._lapse_until = self.t_s + self.rng.exponential(self.lapse_mean_s)
            return True
        return False

    def _switch(self, mode: str) -> None:
        if mode == self.mode:
            self._pending = None
            return
        if self._pending is None or self._pending[0] != mode:
            delay = self.reaction_median_s * fx.exp(self.reaction_sigma * self.rng.normal())
            self._pending = (mode, self.t_s + delay)
        if self.t_s >= self._pending[1]:
            self.mode, self._pending = mode, None
            self._offset = self.rng.normal(0.0, self.motor_noise, 2).tolist()

    def _noisy(self, target: tuple[float, float, float], scale: float) -> np.ndarray:
        reach = min(max(target[0] + scale * self._offset[0], 0.0), 1.0)
        height = min(max(target[1] + scale * self._offset[1], 0.0), 1.0)
        return np.array([reach, height, target[2]])


def near(a_reach: float, a_height: float, b_reach: float, b_height: float) -> bool:
    """Whether two points (reach, height) are within :data:`NEAR` of each other."""
    return math.hypot(a_reach - b_reach, a_height - b_height) < NEAR


def ball_is_free(view: View) -> bool:
    """Nobody holds the ball."""
    return view.i_hold < 0.5 and view.other_holds < 0.5


def ball_resting(view: View, max_speed: float = 0.3) -> bool:
    """The free ball lies (nearly) still on the floor."""
    speed = math.hypot(view.ball_reach_vel, view.ball_height_vel)
    return ball_is_free(view) and view.ball_height < 0.05 and speed < max_speed


def grip_target(view: View) -> tuple[float, float]:
    """Hand posture that puts the ball in front of the hand (for grasping it)."""
    return view.ball_reach - view.geometry.grip_reach, view.ball_height


def within_reach(view: View, reach: float, height: float) -> bool:
    """Whether a hand target is inside the hand's range (with the touch margin)."""
    return -0.05 <= reach <= 1.08 and -0.05 <= height <= 1.05


def offer_target(view: View) -> tuple[float, float]:
    """Hand posture that holds the ball out to the other's hand."""
    return view.other_hand_reach - 2 * view.geometry.grip_reach, view.other_height


def asks_for_ball(view: View, out_reach: float) -> bool:
    """The other holds its empty hand out to me (beyond ``out_reach``), closed, still, in reach."""
    still = abs(view.other_reach_vel) < STILL_SPEED and abs(view.other_height_vel) < STILL_SPEED
    out = view.other_reach > out_reach and view.other_grasp > 0.5 and view.other_holds < 0.5
    return out and still and within_reach(view, *offer_target(view))


def other_has_hold_of(view: View) -> bool:
    """The other's hand is closed around the ball (it would hold it if I let go)."""
    return other_grips_ball(view.vector)


def offer(view: View) -> tuple[float, float, float]:
    """Hold the ball out to the other's hand; let go once the other has hold of it."""
    reach, height = offer_target(view)
    return reach, height, RELEASED if other_has_hold_of(view) else PRESSED


def take(view: View) -> tuple[float, float, float]:
    """Bring the hand to the ball, pressing the button on the way in.

    The hand aims a little short of the ball and closes as it arrives, so an
    open hand never bats the ball away; a closed hand that touches it holds it.
    """
    reach, height = grip_target(view)
    reach -= APPROACH_GAP
    clipped = min(max(reach, 0.0), 1.0), max(height, 0.0)
    close = math.hypot(view.own_reach - clipped[0], view.own_height - clipped[1]) < CLOSE_WITHIN
    return reach, height, PRESSED if close else RELEASED

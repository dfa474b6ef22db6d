"""Players that do not co-create: a random-action player, a clock, a still one, a ceiling.

They are the baselines of every study (the same seat filled by something
that does not learn) and the partners the conformance checks of
:mod:`cocreate_ma.testing` play against, so they live in the core package;
:mod:`partners.baselines` names them for scenarios (``random``, ``clock``,
``still``, ``ceiling_passer``).
"""

from __future__ import annotations

import numpy as np

from cocreate_ma.players.contracts import Decision, Step
from cocreate_ma.players.frames import (
    LET_GO_GRASP,
    anchor,
    hands_over,
    other_has_hold,
    relative_posture,
)
from cocreate_ma.world.config import WorldConfig
from cocreate_ma.world.observation import DEFAULT_GEOMETRY, INDEX, Geometry

#: The co-creation agent's action levels per dimension (paper: 0.1 ... 0.9).
LEVELS = np.array([0.1, 0.3, 0.5, 0.7, 0.9])


class RandomPlayer:
    """Picks a uniformly random action of the agent's grid every ``interval_s``.

    The baseline for emergence: it acts on the same clock and the same 125
    actions as the co-creation agent, but learns nothing. With ``relative``
    its actions are read in the frame of what they aim at, as the intent
    model's are (:mod:`cocreate_ma.players.frames`): the baseline on the
    same action set as that agent.

    Args:
        interval_s: Seconds between actions (the agent acts once a second).
        relative: Read each action relative to the ball (or, holding it, to
            the other's hand), followed as it moves.
        hand_over: Let go of the ball while the other's closed hand has hold
            of it, as the intent model does (its ``hand_over``).
    """

    info_fields: tuple[str, ...] = ("action_index",)

    def __init__(
        self, interval_s: float = 1.0, relative: bool = False, hand_over: bool = False
    ) -> None:
        if interval_s <= 0:
            raise ValueError(f"RandomPlayer: interval_s must be positive, got {interval_s}")
        self.interval_s = float(interval_s)
        self.relative = bool(relative)
        self.hand_over = bool(hand_over)
        self.grip_reach = DEFAULT_GEOMETRY.grip_reach
        self.reset(None)

    def use_world(self, config: WorldConfig) -> None:
        """Take the world's grip distance (relative actions aim with it)."""
        self.grip_reach = Geometry.of(config).grip_reach

    def reset(self, seed: int | np.random.SeedSequence | None = None) -> None:
        """Fresh randomness; the first action comes at the first step."""
        self.rng = np.random.default_rng(seed)
        self.t_s = 0.0
        self._next_s = 0.0
        self._index = 0
        self._action = np.array([0.3, 0.5, 0.2])
        self._holding = False

    def act(self, observation: np.ndarray) -> Decision:
        """A new random grid action each interval; the last one in between."""
        if self.t_s >= self._next_s - 1e-9:
            self._holding = bool(observation[INDEX["i_hold"]] > 0.5)
            self._index = self._choose(np.asarray(observation, dtype=float))
            i, j, k = np.unravel_index(self._index, (5, 5, 5))
            self._action = LEVELS[[i, j, k]].astype(float)
            self._next_s += self.interval_s
        action = self._action.copy()
        if self.relative:
            at = anchor(np.asarray(observation, dtype=float), self.grip_reach, self._holding)
            action = relative_posture(action, at)
        if self.hand_over and hands_over(self._action, self._holding, observation):
            action[2] = LET_GO_GRASP
        return Decision(action, {"action_index": float(self._index)})

    def _choose(self, observation: np.ndarray) -> int:
        """The grid index of the next action (``_holding`` is already the decision's)."""
        return int(self.rng.integers(125))

    def observe(self, step: Step) -> None:
        """Advance the clock."""
        self.t_s = step.t_s


class Clock:
    """An oblivious player: one posture, the hand closing and opening on a fixed period.

    A stricter baseline than the random player for games a partner could
    carry: it holds its hand out and "asks" and "lets go" like clockwork,
    whatever happens.

    Args:
        posture: The (reach, height) held all session.
        period_s: One closed half and one open half.
    """

    info_fields: tuple[str, ...] = ()

    def __init__(self, posture: tuple[float, float] = (0.7, 0.4), period_s: float = 3.0) -> None:
        if len(posture) != 2 or not all(0.0 <= float(v) <= 1.0 for v in posture):
            raise ValueError(f"Clock: posture must be two numbers in [0, 1], got {posture}")
        if not period_s > 0:
            raise ValueError(f"Clock: period_s must be positive, got {period_s}")
        self.posture = (float(posture[0]), float(posture[1]))
        self.period_s = float(period_s)
        self.t_s = 0.0

    def reset(self, seed: int | np.random.SeedSequence | None = None) -> None:
        """Start the clock again (it uses no randomness)."""
        self.t_s = 0.0

    def act(self, observation: np.ndarray) -> Decision:
        """Closed in the first half of each period, open in the second."""
        closed = (self.t_s % self.period_s) < self.period_s / 2
        return Decision(np.array([*self.posture, 0.8 if closed else 0.1]))

    def observe(self, step: Step) -> None:
        """Keep the time."""
        self.t_s = step.t_s


class Still:
    """A partner who never moves: hand at rest, open (the unresponsive baseline).

    Args:
        posture: The posture held all session.
    """

    info_fields: tuple[str, ...] = ()

    def __init__(self, posture: tuple[float, float, float] = (0.3, 0.5, 0.2)) -> None:
        if len(posture) != 3 or not all(0.0 <= float(v) <= 1.0 for v in posture):
            raise ValueError(f"Still: posture must be three numbers in [0, 1], got {posture}")
        self.posture = tuple(float(v) for v in posture)

    def reset(self, seed: int | np.random.SeedSequence | None = None) -> None:
        """Nothing to reset: a still partner uses no randomness."""

    def act(self, observation: np.ndarray) -> Decision:
        """The same posture, always."""
        return Decision(np.array(self.posture))

    def observe(self, step: Step) -> None:
        """A still partner ignores what happens."""


class CeilingPasser(RandomPlayer):
    """A seat that already knows how to pass: the ceiling, not a baseline of chance.

    It acts once a second, as the agent does, on four of the intent model's
    125 grid actions read in the same relative frame
    (:mod:`cocreate_ma.players.frames`), chosen from what it sees:

    - without the ball: **take** it (reach 0.7, height 0.3, grasp 0.7: at the ball);
    - with a ball just got: **draw it in** (reach 0.1, grasp 0.9) for one decision;
    - then: **give** it (reach 0.7: at the other's hand, closed);
    - once the other's closed hand is at the ball: **let go** (grasp 0.1).

    So it measures what the world and a partner afford a learner that has
    found passing's rule: what the co-creation agent could reach by
    learning. It needs the other to take and to return the ball; alone it
    only carries the ball back and forth.
    """

    #: Grid indices (25 reach + 5 height + grasp level): take and give are one
    #: action, aimed at the ball without it and at the other's hand with it.
    TAKE, DRAW_IN, GIVE, LET_GO = 83, 9, 83, 80

    def __init__(self) -> None:
        super().__init__(relative=True)

    def reset(self, seed: int | np.random.SeedSequence | None = None) -> None:
        """Start without a ball in mind (it uses no randomness)."""
        super().reset(seed)
        self._drawn_in = False

    def _choose(self, observation: np.ndarray) -> int:
        """The next of take, draw in, give and let go."""
        if not self._holding:
            self._drawn_in = False
            return self.TAKE
        if not self._drawn_in:
            self._drawn_in = True
            return self.DRAW_IN
        return self.LET_GO if other_has_hold(observation) else self.GIVE

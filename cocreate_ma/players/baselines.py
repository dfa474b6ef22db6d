"""Players that do not co-create: a random-action player and a still one.

They are the baselines of every study (the same seat filled by something
that does not learn) and the partners the conformance checks of
:mod:`cocreate_ma.testing` play against, so they live in the core package;
:mod:`partners.baselines` names them for scenarios (``random``, ``still``).
"""

from __future__ import annotations

import numpy as np

from cocreate_ma.players.contracts import Decision, Step

#: The co-creation agent's action levels per dimension (paper: 0.1 ... 0.9).
LEVELS = np.array([0.1, 0.3, 0.5, 0.7, 0.9])


class RandomPlayer:
    """Picks a uniformly random action of the agent's grid every ``interval_s``.

    The baseline for emergence: it acts on the same clock and the same 125
    actions as the co-creation agent, but learns nothing.

    Args:
        interval_s: Seconds between actions (the agent acts once a second).
    """

    info_fields: tuple[str, ...] = ("action_index",)

    def __init__(self, interval_s: float = 1.0) -> None:
        if interval_s <= 0:
            raise ValueError(f"RandomPlayer: interval_s must be positive, got {interval_s}")
        self.interval_s = float(interval_s)
        self.reset(None)

    def reset(self, seed: int | np.random.SeedSequence | None = None) -> None:
        """Fresh randomness; the first action comes at the first step."""
        self.rng = np.random.default_rng(seed)
        self.t_s = 0.0
        self._next_s = 0.0
        self._index = 0
        self._action = np.array([0.3, 0.5, 0.2])

    def act(self, observation: np.ndarray) -> Decision:
        """A new random grid action each interval; the last one in between."""
        if self.t_s >= self._next_s - 1e-9:
            self._index = int(self.rng.integers(125))
            i, j, k = np.unravel_index(self._index, (5, 5, 5))
            self._action = LEVELS[[i, j, k]].astype(float)
            self._next_s += self.interval_s
        return Decision(self._action.copy(), {"action_index": float(self._index)})

    def observe(self, step: Step) -> None:
        """Advance the clock."""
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

"""Rewards for RL users: functions of the world state and the step's events.

The env has no task, so its rewards are 0 unless it is given a
``reward_fn(state, events) -> {agent: reward}`` (``CoCreationEnv(reward_fn=...)``):
it is called after every step with the :class:`~cocreate_ma.world.state.WorldState`
and the step's :class:`~cocreate_ma.world.events.Event` tuple; an agent it leaves
out gets 0. If it has a ``reset()`` method (:class:`ResettableReward`), the
env calls it on every ``reset``, so a reward with memory starts each episode
afresh. A reward that
will be pickled (a vectorised env in subprocesses) must be a module-level
class or function, not a lambda.

:class:`ReciprocatedPass` is the worked example: it rewards both seats when
a pass is passed back.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Protocol, runtime_checkable

from cocreate_ma.world.events import Event
from cocreate_ma.world.state import WorldState

AGENTS = ("seat_0", "seat_1")


@runtime_checkable
class ResettableReward(Protocol):
    """A reward function with memory: the env resets it with every episode."""

    def reset(self) -> None:
        """Forget the episode."""
        ...


class ReciprocatedPass:
    """Reward both seats when a hand-to-hand pass is answered by a pass back.

    A *pass* is the ball taken by one seat (a ``grasp`` event) when the other
    seat was the last to release it and it did not land on the floor in
    between (no ``land`` event since the release). A pass that goes back to
    the seat that made the previous pass *reciprocates* it: both seats get
    ``reward`` at that step. Every other step gives 0.

    Args:
        reward: The reward of each seat for a reciprocated pass.
    """

    def __init__(self, reward: float = 1.0) -> None:
        self.reward = float(reward)
        self.reset()

    def reset(self) -> None:
        """Forget the episode: no release, no pass yet."""
        self._released_by: int | None = None  # the seat that let go of the free ball
        self._landed = False
        self._last_pass_to: int | None = None
        #: Reciprocated passes this episode.
        self.count = 0

    def __call__(self, state: WorldState, events: Sequence[Event]) -> dict[str, float]:
        """The step's rewards: ``reward`` to both seats on a reciprocated pass."""
        rewarded = False
        for event in events:
            if event.kind == "release" and event.seat is not None:
                self._released_by, self._landed = int(event.seat), False
            elif event.kind == "land":
                self._landed = True
            elif event.kind == "grasp" and event.seat is not None:
                taker = int(event.seat)
                passed = (
                    self._released_by is not None
                    and self._released_by != taker
                    and not self._landed
                )
                if passed:
                    if self._last_pass_to == self._released_by:
                        rewarded = True
                        self.count += 1
                    self._last_pass_to = taker
                else:
                    self._last_pass_to = None  # a dropped or kept ball breaks the exchange
                self._released_by = None
        value = self.reward if rewarded else 0.0
        return dict.fromkeys(AGENTS, value)

"""Every extension contract of cocreate_ma in one place.

A *player* is anything that sits in a seat: the co-creation agent, a
human-modelled partner, a replay of a recorded seat, or a person at a game
pad. The session loop only ever calls the three methods of :class:`Player`,
so it never needs to know who sits where.

A player may also offer optional capabilities, each a protocol of its own
that the package checks with ``isinstance``: :class:`DeclaresInfoFields`
(numeric info kept as trajectory columns), :class:`LiveSeat` (a person, who
cannot be re-run when a session resumes), :class:`TakesSnapshots` and
:class:`CountsDecisions` (every action's values at each decision, for
``decisions.parquet`` and the play panel) and :class:`HasConfig` (a dataclass
of parameters recorded in the sidecar). A player without one simply goes
without what it gives.

This module is pure (no pybullet): players import it without the physics.
"""

from __future__ import annotations

import inspect
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any, Protocol, runtime_checkable

import numpy as np

from cocreate_ma.world.config import WorldConfig
from cocreate_ma.world.events import Event

__all__ = [
    "CONTRACT",
    "CountsDecisions",
    "Decision",
    "DeclaresInfoFields",
    "Event",
    "HasConfig",
    "LiveSeat",
    "Player",
    "Step",
    "TakesSnapshots",
    "contract_problems",
    "info_fields",
]


@dataclass(frozen=True)
class Decision:
    """What a player does at one control step.

    Attributes:
        action: Target posture ``(reach, height, grasp)`` in [0, 1], shape (3,).
        info: Free-form introspection (for the agent: ruled, habit, motiv of the
            chosen action, prediction error, ...). Values should be plain
            numbers, strings or small sequences so trajectories can store them.
    """

    action: np.ndarray
    info: Mapping[str, Any] = field(default_factory=dict)


@dataclass(frozen=True)
class Step:
    """What a seat learns after the env advanced one control step.

    Attributes:
        t_s: Simulated time at the end of the step, in seconds.
        seat: The observing seat's index (0 or 1).
        observation: The seat's new observation (see :mod:`cocreate_ma.world.observation`).
        events: Symbolic events that happened during the step, in time order,
            in world terms (seats by index).
    """

    t_s: float
    seat: int
    observation: np.ndarray
    events: tuple[Event, ...] = ()


@runtime_checkable
class Player(Protocol):
    """Anything that can sit in a seat.

    A player owns its randomness: ``reset(seed)`` must make everything it does
    afterwards a function of the seed and of what it observed.
    """

    def reset(self, seed: int | np.random.SeedSequence | None = None) -> None:
        """Start a new session; seed all of the player's randomness."""
        ...

    def act(self, observation: np.ndarray) -> Decision:
        """Return the target posture for the coming control step."""
        ...

    def observe(self, step: Step) -> None:
        """Take in the outcome of the last control step."""
        ...


@runtime_checkable
class DeclaresInfoFields(Protocol):
    """A player whose numeric ``Decision.info`` keys become trajectory columns.

    Each key named in ``info_fields`` is stored as the float column
    ``seat{N}_{key}`` (NaN where the info leaves it out or it is no number);
    every other info key goes into the seat's text column.
    """

    @property
    def info_fields(self) -> Sequence[str]:
        """The numeric info keys to keep as columns, in column order."""
        ...


@runtime_checkable
class LiveSeat(Protocol):
    """A seat that may be played live, by a person, and so cannot be re-run.

    While a session resumes, a seat whose ``live`` is true is not asked to
    act: its recorded actions are replayed, and it takes over from the
    record's last step.
    """

    @property
    def live(self) -> bool:
        """Whether the seat is played live now."""
        ...


@runtime_checkable
class TakesSnapshots(Protocol):
    """A player that can show every action's values at its latest decision."""

    def snapshot(self) -> Mapping[str, Any] | None:
        """The latest decision's values, or None before the first decision.

        Returns:
            ``decision`` (how many decisions so far), ``t_s`` (when it was
            taken), ``action`` (the chosen index), and per value and rule
            type an array over every action (e.g. ``motiv_partner``); reading
            it changes nothing in the player.
        """
        ...


@runtime_checkable
class CountsDecisions(Protocol):
    """A player that says cheaply how many decisions it has taken.

    With :class:`TakesSnapshots`, a snapshot is then asked for only after a
    step at which this count changed, instead of after every step.
    """

    @property
    def decision_count(self) -> int:
        """Decisions taken so far: the ``decision`` of the next snapshot."""
        ...


@runtime_checkable
class HasConfig(Protocol):
    """A player whose parameters are a dataclass, recorded whole in the sidecar.

    A ``config`` that is no dataclass instance is not recorded.
    """

    @property
    def config(self) -> Any:
        """The player's parameters (a dataclass instance)."""
        ...


@runtime_checkable
class UsesWorld(Protocol):
    """A player that reads the world it plays in (its geometry, its reach).

    The session calls :meth:`use_world` with the env's world before it
    resets the players, so a partner that aims its hand at a ball aims with
    this world's hand and ball radii, not the default world's.
    """

    def use_world(self, config: WorldConfig) -> None:
        """Take the world's parameters (:class:`~cocreate_ma.world.config.WorldConfig`)."""
        ...


def info_fields(player: Any) -> tuple[str, ...]:
    """The info keys ``player`` keeps as columns (:class:`DeclaresInfoFields`), or none."""
    return tuple(player.info_fields) if isinstance(player, DeclaresInfoFields) else ()


#: The methods a player must have, each called with one argument.
CONTRACT: dict[str, str] = {
    "reset": "reset(seed)",
    "act": "act(observation) -> Decision",
    "observe": "observe(step)",
}


def contract_problems(player: Any) -> list[str]:
    """What keeps ``player`` (a class or an instance) from being a :class:`Player`.

    One line per missing method, or per method that cannot be called with
    its one argument; empty for a player.
    """
    missing = [m for m in CONTRACT if not callable(getattr(player, m, None))]
    problems = []
    if missing:
        needs = ", ".join(list(CONTRACT.values())[:-1]) + " and " + list(CONTRACT.values())[-1]
        problems.append(
            f"it has no {', '.join(m + '()' for m in missing)} (a Player needs {needs})"
        )
    for method, expected in CONTRACT.items():
        fn = getattr(player, method, None)
        if not callable(fn):
            continue
        try:
            sig = inspect.signature(fn)
        except (TypeError, ValueError):  # a builtin without a signature: trust it
            continue
        # A method looked up on the class still takes self.
        args = (None, None) if inspect.isclass(player) and inspect.isfunction(fn) else (None,)
        try:
            sig.bind(*args)
        except TypeError:
            problems.append(f"its {method}{sig} cannot be called as {expected}")
    return problems

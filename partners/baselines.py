"""Baseline players: the same seat filled by something that does not co-create.

The random-action and still players are core (:mod:`cocreate_ma.players.baselines`,
which the conformance checks play against) and named here for scenarios.
"""

from __future__ import annotations

from typing import Any

from cocreate_ma.players.baselines import CeilingPasser, Clock, RandomPlayer, Still

__all__ = ["CeilingPasser", "Clock", "RandomPlayer", "Still", "no_habituation_agent"]


def no_habituation_agent(preset: str = "fast", **params: Any) -> Any:
    """The co-creation agent with habituation switched off (habit stays 0).

    The baseline for the paper's claim that habituation matters: it learns
    the same rules and prefers the same predictable actions, but never tires
    of them. Takes the agent's keyword parameters except ``habituation``.
    """
    from cocreate_ma.agent import CoCreationAgent

    if "habituation" in params:
        raise ValueError("no_habituation_agent: habituation is always off")
    return CoCreationAgent(preset=preset, habituation=False, **params)

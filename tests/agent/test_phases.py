"""The paper's phases against a synthetic contingent responder (no physics).

The responder is a partner who mostly waits: after any action it stays at
rest (with a little motor noise), but after two of the 125 actions it
answers with a distinct posture. The agent should explore (phase 1), find
the contingent actions by chance (2), come back to them more often than
chance (3), and habituate and move away (4) — sooner with γ = 3 than γ = 1.
Measured here over 4 seeds of 180 decisions (chance for two actions: 180 ·
2 / 125 = 2.9 choices), with the default (joint) memory: fast tries 101-125
distinct actions, first finds a contingent one at decision 41-52 and chooses
them 4-6 times; slow tries 59-65 and chooses them 7-9 times; neither repeats
one twice in a row. (The pooled memory: fast 71-82 distinct, found at
decision 17-41, 7-8 choices; slow 65-71 distinct, 9-10 choices.)
"""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from cocreate_ma.agent import CoCreationAgent
from cocreate_ma.players.contracts import Step
from cocreate_ma.world.observation import FIELDS, INDEX

CONTINGENT = (62, 112)
ANSWER = np.array([0.9, 0.2, 0.8])
REST = np.array([0.3, 0.5, 0.2])
DECISIONS, HZ, SEEDS = 180, 20, range(4)
CHANCE = DECISIONS * len(CONTINGENT) / 125


def session(preset: str, seed: int) -> list[int]:
    """The agent's chosen actions against the responder."""
    agent = CoCreationAgent(preset=preset, motion="jump")
    agent.reset(seed)
    noise = np.random.default_rng(1000 + seed)
    obs = np.zeros(len(FIELDS), np.float32)
    obs[INDEX["ball_reach"]] = 1.5
    other = REST.copy()
    chosen: list[int] = []
    for k in range(DECISIONS * HZ):
        decision = agent.act(obs)
        if decision.info["decided"]:
            chosen.append(int(decision.info["action_index"]))
            answered = chosen[-1] in CONTINGENT
            other = ANSWER if answered else REST + noise.normal(0.0, 0.02, 3)
        obs = obs.copy()
        obs[0:3] = decision.action
        obs[5:8] = other
        obs[INDEX["other_hand_reach"]] = 1.79 - other[0]
        agent.observe(Step((k + 1) / HZ, 0, obs, ()))
    return chosen


@pytest.fixture(scope="module")
def runs() -> dict[str, list[list[int]]]:
    return {preset: [session(preset, s) for s in SEEDS] for preset in ("fast", "slow")}


def hits(actions: list[int]) -> int:
    return sum(a in CONTINGENT for a in actions)


def longest_run(actions: list[int]) -> int:
    runs_ = [len(list(g)) for k, g in itertools.groupby(a in CONTINGENT for a in actions) if k]
    return max(runs_, default=0)


def test_phase_1_explores_many_actions(runs: dict[str, list[list[int]]]) -> None:
    for preset, floor in (("fast", 80), ("slow", 45)):
        assert all(len(set(a)) >= floor for a in runs[preset]), preset


def test_phase_2_finds_the_contingent_actions(runs: dict[str, list[list[int]]]) -> None:
    for actions in runs["fast"] + runs["slow"]:
        assert hits(actions) >= 2


def test_phase_3_comes_back_more_often_than_chance(runs: dict[str, list[list[int]]]) -> None:
    assert np.mean([hits(a) for a in runs["fast"]]) > 1.3 * CHANCE
    assert np.mean([hits(a) for a in runs["slow"]]) > 2.0 * CHANCE


def test_phase_4_habituates_sooner_with_fast_habituation(
    runs: dict[str, list[list[int]]],
) -> None:
    fast = [hits(a) for a in runs["fast"]]
    slow = [hits(a) for a in runs["slow"]]
    assert np.mean(slow) > np.mean(fast)
    # It moves away: never stuck on a contingent action for long.
    assert max(longest_run(a) for a in runs["fast"]) <= 3

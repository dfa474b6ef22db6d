"""The co-creation agent on a physics-free toy, and the Player conformance check."""

from __future__ import annotations

import pickle
import subprocess
import sys

import numpy as np
import pytest

from cocreate_ma.agent import AgentConfig, CoCreationAgent
from cocreate_ma.agent.actions import action_grid
from cocreate_ma.players.contracts import Step
from cocreate_ma.world.events import Event
from cocreate_ma.world.observation import FIELDS, INDEX

CONTINGENT = (12, 87)


def _toy_session(agent: CoCreationAgent, seed: int, seconds: int = 120) -> CoCreationAgent:
    """20 Hz steps; the partner answers two actions predictably and the rest at random.

    The ball rests on the floor in the middle, so the ball rule's response is
    near-deterministic. No physics.
    """
    rng = np.random.default_rng(1000 + seed)
    grid = action_grid()
    agent.reset(seed)
    obs = np.zeros(len(FIELDS))
    obs[INDEX["ball_reach"]], obs[INDEX["ball_height"]] = 1.0, 0.0
    other = np.array([0.3, 0.5, 0.2])
    for step in range(seconds * 20):
        decision = agent.act(obs)
        obs[0:3] = decision.action
        if step % 20 == 10:  # the partner reacts half a second after each decision
            a = int(np.argmin(((grid - decision.action) ** 2).sum(axis=1)))
            if a in CONTINGENT:
                other = np.array([0.9, 0.2, 0.8]) if a == CONTINGENT[0] else np.full(3, 0.1)
            else:
                other = rng.random(3)
            obs[5:8] = other
        obs[INDEX["ball_reach"]] = 1.0 + 0.01 * rng.standard_normal()
        agent.observe(Step((step + 1) / 20, 0, obs.copy(), ()))
    return agent


def test_same_seed_same_session() -> None:
    runs = [_toy_session(CoCreationAgent(), seed=3, seconds=40).action_history for _ in range(2)]
    assert runs[0] == runs[1]
    other = _toy_session(CoCreationAgent(), seed=4, seconds=40).action_history
    assert other != runs[0]


def test_exploration_comes_from_the_model() -> None:
    # On this toy (120 decisions, seeds 0-1) the default (joint: the action
    # kernel in the conditional and in p(c, a)) and the pooled variant (that
    # kernel on p(c, a) only) try dozens of actions and find the contingent ones;
    # exact action matching everywhere gives untried actions zero trust and
    # locks onto a handful.
    for seed in (0, 1):
        joint = _toy_session(CoCreationAgent(), seed)
        exact = _toy_session(
            CoCreationAgent(memory="pooled", density_action_bandwidth=None, pool_info=False), seed
        )
        pooled = _toy_session(CoCreationAgent(memory="pooled"), seed)
        assert pooled.distinct_actions() >= 40
        assert pooled._rules[0].memory.config.action_bandwidth == 0.0
        assert set(CONTINGENT) & set(pooled.action_history)
        assert joint.distinct_actions() >= 40
        assert exact.distinct_actions() <= 15
        assert set(CONTINGENT) & set(joint.action_history)
        assert joint.action_entropy() > exact.action_entropy()


def test_memory_bandwidths_are_validated() -> None:
    for bad in (float("nan"), -0.1, float("inf")):
        with pytest.raises(ValueError, match="density_action_bandwidth must be finite"):
            CoCreationAgent(memory="pooled", density_action_bandwidth=bad)
        with pytest.raises(ValueError, match="action_bandwidth must be finite"):
            CoCreationAgent(action_bandwidth=bad)


def test_habit_bandwidth_follows_the_memory_scaled() -> None:
    agent = _toy_session(CoCreationAgent(habit_bandwidth_scale=0.5), seed=0, seconds=40)
    agent.act(np.zeros(len(FIELDS)))  # a decision syncs the trace with refitted bandwidths
    for rule in agent._rules:
        np.testing.assert_allclose(rule.habit.bandwidth, 0.5 * rule.memory.bandwidths[0])
    with pytest.raises(ValueError, match="habit_bandwidth_scale"):
        CoCreationAgent(habit_bandwidth_scale=0.0)


def test_learning_bookkeeping_and_info() -> None:
    agent = _toy_session(CoCreationAgent(preset="slow"), seed=0, seconds=10)
    assert agent.config.gamma == 1.0
    # One observation per rule per second (the timer), none before the first decision.
    assert [len(r.memory) for r in agent._rules] == [10, 10]
    decision = agent.act(np.zeros(len(FIELDS)))
    assert set(agent.info_fields) <= set(decision.info)
    assert all(np.isfinite(v) for v in decision.info.values())
    assert 0 <= decision.info["action_index"] < 125


def test_never_habituating_baseline_keeps_zero_habit() -> None:
    agent = _toy_session(CoCreationAgent(habituation=False), seed=0, seconds=20)
    assert all(len(r.habit) == 0 for r in agent._rules)
    assert all(agent._decision_info[f"habit_{r.spec.name}"] == 0.0 for r in agent._rules)


def test_pickled_agent_continues_identically() -> None:
    agent = _toy_session(CoCreationAgent(), seed=2, seconds=15)
    copy = pickle.loads(pickle.dumps(agent))
    obs = np.full(len(FIELDS), 0.4)
    for t in range(40):
        d1, d2 = agent.act(obs), copy.act(obs)
        assert np.array_equal(d1.action, d2.action) and d1.info == d2.info
        for a in (agent, copy):
            a.observe(Step(15 + (t + 1) / 20, 0, obs, ()))


def test_agent_never_imports_pybullet() -> None:
    code = "import sys, cocreate_ma.agent; assert 'pybullet' not in sys.modules"
    subprocess.run([sys.executable, "-c", code], check=True)


@pytest.mark.slow
def test_player_conformance_in_the_real_world() -> None:
    pytest.importorskip("pybullet")
    from cocreate_ma.testing import check_player

    check_player(CoCreationAgent, {"preset": "fast"}, steps=200)


def _partner_session(agent: CoCreationAgent, mirror: bool, seconds: int = 60) -> CoCreationAgent:
    """The partner either holds still or, half a second after each decision, copies the action.

    A copy comes with a ``stop`` event of the partner's hand, as the event
    detector reports a hand that arrives.
    """
    agent.reset(0)
    obs = np.zeros(len(FIELDS))
    obs[5:8] = (0.4, 0.4, 0.2)
    for step in range(seconds * 20):
        action = agent.act(obs).action
        obs[0:3] = action
        events: tuple[Event, ...] = ()
        if mirror and step % 20 == 10:
            obs[5:8] = action
            events = (Event((step + 1) / 20, "stop", "seat_1", 1, 0.0, 0.0, 0.0, 0.0),)
        agent.observe(Step((step + 1) / 20, 0, obs.copy(), events))
    return agent


def test_excitement_is_off_by_default_and_rises_with_an_answering_partner() -> None:
    plain = CoCreationAgent()
    assert "excitement" not in plain.info_fields
    assert "excitement" not in plain.act(np.zeros(len(FIELDS))).info
    # A partner who never moves is not excited: the extension changes nothing.
    still = _partner_session(CoCreationAgent(excitement_samples=8.0), mirror=False)
    assert "excitement" in still.info_fields
    assert still.excitement == 0.0
    assert still.action_history == _partner_session(CoCreationAgent(), False).action_history
    # A partner who answers every action predictably (it copies it) is: each
    # habit increment shrinks by (1 - excitement).
    excited = _partner_session(CoCreationAgent(excitement_samples=8.0), mirror=True)
    assert excited.excitement > 0.3
    habit = {
        name: sum(r.habit.state_dict()["increments"].sum() for r in agent._rules)
        for name, agent in (
            ("plain", _partner_session(CoCreationAgent(), True)),
            ("ex", excited),
        )
    }
    assert habit["ex"] < 0.8 * habit["plain"]


def test_excitement_is_validated() -> None:
    for bad in (-1.0, 0.5, float("inf")):
        with pytest.raises(ValueError, match="excitement_samples"):
            AgentConfig(excitement_samples=bad)

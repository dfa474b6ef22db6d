"""The optional capabilities of a player: each a protocol, found with isinstance."""

from __future__ import annotations

import dataclasses

from cocreate_ma.agent import CoCreationAgent
from cocreate_ma.environment.rewards import ReciprocatedPass, ResettableReward
from cocreate_ma.live.person import Person
from cocreate_ma.players.contracts import (
    CountsDecisions,
    DeclaresInfoFields,
    HasConfig,
    LiveSeat,
    Player,
    TakesSnapshots,
    info_fields,
)
from cocreate_ma.record.provenance import player_parameters
from partners.baselines import RandomPlayer


class Bare:
    """A player with the three methods and nothing else."""

    def reset(self, seed=None):
        pass

    def act(self, observation):
        raise NotImplementedError

    def observe(self, step):
        pass


def test_the_agent_offers_snapshots_counts_info_fields_and_a_config():
    agent = CoCreationAgent(preset="fast")
    for capability in (Player, DeclaresInfoFields, TakesSnapshots, CountsDecisions, HasConfig):
        assert isinstance(agent, capability), capability.__name__
    assert not isinstance(agent, LiveSeat)
    assert info_fields(agent) == tuple(agent.info_fields)
    assert player_parameters(agent)["params"]["config"] == dataclasses.asdict(agent.config)


def test_a_bare_player_offers_nothing_and_goes_without():
    bare = Bare()
    assert isinstance(bare, Player)
    for capability in (DeclaresInfoFields, TakesSnapshots, CountsDecisions, HasConfig, LiveSeat):
        assert not isinstance(bare, capability), capability.__name__
    assert info_fields(bare) == ()
    assert "config" not in player_parameters(bare)["params"]


def test_a_person_is_a_live_seat_and_a_baseline_declares_its_info():
    assert isinstance(Person(), LiveSeat)
    assert isinstance(RandomPlayer(), DeclaresInfoFields)
    assert info_fields(RandomPlayer()) == ("action_index",)


def test_a_config_that_is_no_dataclass_is_not_recorded():
    bare = Bare()
    bare.config = {"a": 1}
    assert isinstance(bare, HasConfig)
    assert "config" not in player_parameters(bare)["params"]


def test_a_reward_with_memory_is_resettable_and_a_plain_function_is_not():
    assert isinstance(ReciprocatedPass(), ResettableReward)
    assert not isinstance(lambda state, events: {}, ResettableReward)

"""The intent extension and its partner: relative actions, trust's prior, assisting."""

from __future__ import annotations

import numpy as np
import pytest
from helpers import Script

import cocreate_ma
from cocreate_ma.agent import CoCreationAgent
from cocreate_ma.agent.actions import action_grid, anchor, relative_posture
from cocreate_ma.agent.config import MODELS, AgentConfig
from cocreate_ma.agent.indices import trust, trust_with_prior
from cocreate_ma.session import run_session
from cocreate_ma.world.config import world_preset
from cocreate_ma.world.observation import FIELDS, INDEX, Geometry
from partners.naive import NaiveParticipant

ATTENTIVE = {"reaction_median_s": 0.3, "lapse_rate_per_s": 0.0, "hold_s": 0.6}


def observation(**fields):
    o = np.zeros(len(FIELDS))
    for k, v in fields.items():
        o[INDEX[k]] = v
    return o


def test_the_paper_model_is_the_default_and_the_intent_model_names_its_mechanisms():
    assert AgentConfig.from_params({}) == AgentConfig()
    assert AgentConfig().model == "paper" and not AgentConfig().relative_actions
    intent = AgentConfig.from_params({"model": "intent", "preset": "slow"})
    assert intent.model == "intent" and intent.gamma == 1.0
    for key, value in MODELS["intent"].items():
        assert getattr(intent, key) == value
    ablated = AgentConfig.from_params({"model": "intent", "relative_actions": False})
    assert not ablated.relative_actions and ablated.excitement_samples == 20.0


def test_an_unknown_model_or_a_bad_prior_count_is_named():
    with pytest.raises(ValueError, match="model must be one of paper, intent; got 'intnet'"):
        AgentConfig.from_params({"model": "intnet"})
    with pytest.raises(ValueError, match="trust_prior_count"):
        AgentConfig.from_params({"trust_prior_count": -1.0})


def test_the_anchor_is_the_ball_or_with_the_ball_the_other_hand():
    grip = 0.1
    free = observation(ball_reach=0.8, ball_height=0.2, other_hand_reach=1.5)
    assert anchor(free, grip) == pytest.approx((0.7, 0.2))
    held = observation(i_hold=1.0, ball_reach=0.5, other_hand_reach=1.0, other_height=0.4)
    assert anchor(held, grip) == pytest.approx((0.8, 0.4))
    far = observation(ball_reach=2.2, ball_height=-0.1)
    assert anchor(far, grip) == (1.0, 0.0)  # clipped to the hand's range


def test_one_action_aims_at_the_anchor_wherever_it_is():
    take = action_grid()[3 * 25 + 1 * 5 + 3]  # reach 0.7, height 0.3, closed
    for at in ((0.2, 0.0), (0.6, 0.4), (1.0, 0.1)):
        assert relative_posture(take, at) == pytest.approx((*at, 0.7))
    assert relative_posture(action_grid()[0], (0.7, 0.0))[0] == pytest.approx(0.1)


def test_trust_with_a_prior_count_lifts_untried_actions_and_fades_as_memory_fills():
    log_count = np.full(125, -np.inf)
    log_count[0] = np.log(10.0)
    plain = trust(log_count, 10, 0.5)
    lifted = trust_with_prior(log_count, 10, 0.5, 0.02)
    assert plain[1] == 0.0 and lifted[1] > 0.0 and lifted[0] > lifted[1]
    later = trust_with_prior(log_count + np.log(100.0), 1000, 0.5, 0.02)
    assert later[1] < lifted[1]


@pytest.mark.slow
def test_the_relative_agent_aims_at_the_ball_in_the_world_it_is_in():
    """Sent to "take", a relative agent goes to the lying ball and takes it."""
    agent = CoCreationAgent(model="intent", motion="jump")
    env = cocreate_ma.parallel_env(duration_s=2.0, ball_start="middle", world="afford")
    try:
        agent.use_world(env.world.config)
        obs, _ = env.reset(seed=0)
        agent.reset(0)
        agent._action = 3 * 25 + 1 * 5 + 3  # take: the frame puts it at the ball
        agent._next_decision_s = 1e9
        held = []
        for _ in range(40):
            decision = agent.act(obs["seat_0"])
            obs, *_ = env.step({"seat_0": decision.action, "seat_1": np.array([0.3, 0.5, 0.2])})
            held.append(env.state_now.holder)
        assert 0 in held
    finally:
        env.close()
    assert agent.grip_reach == Geometry.of(world_preset("afford")).grip_reach


def _run(other, participant, seconds, ball_start="seat_1"):
    env = cocreate_ma.parallel_env(duration_s=seconds, ball_start=ball_start, world="afford")
    try:
        return run_session(env, [other, participant], seed=1)
    finally:
        env.close()


def _first_grasp(trajectory, seat):
    return next((e.t_s for e in trajectory.events if e.kind == "grasp" and e.seat == seat), None)


@pytest.mark.slow
def test_the_assisting_participant_brings_the_ball_into_a_held_out_closed_hand():
    asking = Script((8.0, (0.8, 0.5, 0.8)))
    t = _run(asking, NaiveParticipant(**ATTENTIVE, assist=True, patience_s=8.0), 8.0)
    assert _first_grasp(t, 0) is not None


@pytest.mark.slow
def test_the_assisting_participant_waits_for_a_hand_held_out():
    """A closed hand kept near its own body is not assisted; one held out is."""
    modes = []
    for posture in ((0.2, 0.5, 0.8), (0.8, 0.5, 0.8)):
        participant = NaiveParticipant(**{**ATTENTIVE, "hold_s": 1.4}, assist=True)
        t = _run(Script((3.0, posture)), participant, 3.0)
        modes.append({info.get("mode") for info in t.infos(1)})
    assert "assist" not in modes[0] and "assist" in modes[1]


@pytest.mark.slow
def test_the_assisting_participant_takes_only_a_ball_brought_out_to_it():
    """A ball kept at the other's body is not reached for; one brought out to me is."""

    def reaches_for_it(script):
        t = _run(script, NaiveParticipant(**ATTENTIVE, assist=True), 4.0, ball_start="seat_0")
        return "take" in {info.get("mode") for info in t.infos(1)}

    assert not reaches_for_it(Script((4.0, (0.3, 0.5, 0.8))))
    assert reaches_for_it(Script((1.0, (0.3, 0.5, 0.8)), (4.0, (0.8, 0.5, 0.8))))


@pytest.mark.slow
@pytest.mark.parametrize("seed", range(4))
def test_a_clock_gets_no_game_from_the_assisting_participant(seed):
    """An oblivious hand held out, closing and opening on a clock, reciprocates nothing."""
    from cocreate_ma import games
    from cocreate_ma.players.baselines import Clock

    env = cocreate_ma.parallel_env(duration_s=90.0, ball_start="seat_1", world="afford")
    try:
        t = run_session(env, [Clock((0.7, 0.4), 3.0), NaiveParticipant(assist=True)], seed=seed)
    finally:
        env.close()
    assert not [d for d in games.detect(t).detections if d.reciprocated]


def test_a_random_player_in_the_relative_frame_aims_at_the_ball():
    from cocreate_ma.players.baselines import RandomPlayer

    player = RandomPlayer(relative=True)
    player.reset(3)
    o = observation(ball_reach=0.5, ball_height=0.0)
    action = player.act(o).action
    level = action_grid()[player._index]
    assert action == pytest.approx(relative_posture(level, anchor(o, player.grip_reach)))


@pytest.mark.slow
def test_a_ball_got_with_the_hand_out_is_offered_by_drawing_it_in_and_out_again():
    """Where the other got the ball is no bar: from its hand's nearest since, out is an offer."""

    def takes_after(script, seconds):
        participant = NaiveParticipant(**ATTENTIVE, assist=True, patience_s=8.0)
        t = _run(script, participant, seconds)
        got = _first_grasp(t, 0)
        assert got is not None and got < 5.0  # assisted into the hand held out
        infos, t_s = t.infos(1), t.column("t_s")
        return [s for s, i in zip(t_s, infos, strict=True) if s > got and i.get("mode") == "take"]

    out = (0.8, 0.5, 0.8)
    assert not takes_after(Script((12.0, out)), 12.0)
    assert takes_after(Script((6.0, out), (8.0, (0.3, 0.5, 0.8)), (12.0, out)), 12.0)


def test_a_gripped_ball_is_let_go_only_with_the_hand_over():
    from cocreate_ma.players.baselines import RandomPlayer
    from cocreate_ma.players.frames import other_has_hold

    gripped = observation(
        i_hold=1.0, other_grasp=0.9, other_hand_reach=0.6, ball_reach=0.55, other_height=0.4
    )
    gripped[INDEX["ball_height"]] = 0.45
    assert other_has_hold(gripped)
    loose = gripped.copy()
    loose[INDEX["other_grasp"]] = 0.2
    assert not other_has_hold(loose)
    grasps = []
    for hand_over, reach in ((False, 0.7), (True, 0.7), (True, 0.5)):
        player = RandomPlayer(hand_over=hand_over)
        player.reset(3)
        player._next_s = 1e9  # no new decision: it decided holding the ball, closed
        player._action, player._holding = np.array([reach, 0.5, 0.9]), True
        grasps.append(player.act(gripped).action[2])
    assert grasps == [0.9, 0.1, 0.9]  # only a hand held out gives


class _Giver(CoCreationAgent):
    """The intent agent that always chooses give (closed, at the other's hand)."""

    def _decide(self, observation):
        super()._decide(observation)
        self._action = 3 * 25 + 1 * 5 + 3
        self._target = self._grid[self._action].copy()


@pytest.mark.slow
@pytest.mark.parametrize("hand_over", [False, True])
def test_the_intent_agent_hands_the_ball_over_to_a_grip(hand_over):
    """Holding the ball out to the participant, closed: it gets it only from a hand that yields."""
    giver = _Giver(model="intent", hand_over=hand_over)
    t = _run(giver, NaiveParticipant(**ATTENTIVE, assist=True), 8.0, ball_start="seat_0")
    assert (1 in set(t.column("holder").tolist())) == hand_over


@pytest.mark.slow
def test_the_ceiling_passes_with_the_participant_and_plays_nothing_alone():
    from cocreate_ma import games
    from cocreate_ma.players.baselines import CeilingPasser, Still

    def reciprocated(other):
        env = cocreate_ma.parallel_env(duration_s=60.0, ball_start="seat_0", world="afford")
        try:
            t = run_session(env, [CeilingPasser(), other], seed=2)
        finally:
            env.close()
        return {d.game for d in games.detect(t).detections if d.reciprocated}

    assert "passing" in reciprocated(NaiveParticipant(assist=True))
    assert not reciprocated(Still())

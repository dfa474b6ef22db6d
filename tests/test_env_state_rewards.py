"""The env for RL users: global state, its space, the registered name, reward_fn."""

from __future__ import annotations

import pickle

import numpy as np
import pytest
from pettingzoo.test import parallel_api_test, state_test

import cocreate_ma
from cocreate_ma.environment.rewards import ReciprocatedPass
from cocreate_ma.players.contracts import Step
from cocreate_ma.testing import CLOSED, OPEN, Scripted, swap_seats
from cocreate_ma.world.observation import STATE_FIELDS, STATE_INDEX

pytestmark = pytest.mark.slow


def test_pettingzoo_state_test():
    state_test(cocreate_ma.env(duration_s=20), cocreate_ma.parallel_env(duration_s=20), 200)


def test_parallel_api_with_a_reward_fn():
    parallel_api_test(cocreate_ma.parallel_env(duration_s=20, reward_fn=ReciprocatedPass()), 300)


def test_state_is_the_world_in_one_frame():
    env = cocreate_ma.parallel_env(duration_s=2, ball_start="seat_0")
    env.reset(seed=3)
    state = env.state()
    assert state.shape == env.state_space.shape == (len(STATE_FIELDS),)
    assert state.dtype == np.float32 and env.state_space.contains(state)
    world = env.state_now
    assert state[STATE_INDEX["holder_0"]] == 1 and state[STATE_INDEX["holder_1"]] == 0
    assert state[STATE_INDEX["ball_x_m"]] == pytest.approx(world.ball_pos_m[0], abs=1e-6)
    assert state[STATE_INDEX["seat1_x_m"]] == pytest.approx(world.hand_pos_m[1, 0], abs=1e-6)
    assert state[STATE_INDEX["time_fraction"]] == 0
    for _ in range(20):
        env.step({"seat_0": [0.9, 0.2, 0.8], "seat_1": [0.1, 0.7, 0.2]})
    state = env.state()
    assert state[STATE_INDEX["time_fraction"]] == pytest.approx(0.5)
    assert state[STATE_INDEX["seat0_target_reach"]] == pytest.approx(0.9)
    assert state[STATE_INDEX["seat1_target_height"]] == pytest.approx(0.7)
    assert state[STATE_INDEX["seat0_reach"]] == pytest.approx(env.state_now.posture[0, 0], abs=1e-6)
    env.close()
    with pytest.raises(RuntimeError, match="reset"):
        env.state()


def test_metadata_name_is_the_registered_id():
    from pettingzoo import make

    assert cocreate_ma.parallel_env().metadata["name"] == cocreate_ma.ENV_ID
    assert make("parallel", cocreate_ma.ENV_ID, duration_s=1).metadata["name"] == cocreate_ma.ENV_ID
    assert make("aec", cocreate_ma.ENV_ID, duration_s=1).metadata["name"] == cocreate_ma.ENV_ID


def hand_over():
    return [
        (1.0, (0.9, 0.5, CLOSED), (0.9, 0.5, CLOSED)),
        (0.4, (0.9, 0.5, OPEN), (0.9, 0.5, CLOSED)),
        (1.0, (0.2, 0.5, OPEN), (0.2, 0.5, CLOSED)),
    ]


def dropped_pass():
    return [
        (1.0, (0.9, 0.5, CLOSED), (0.2, 0.5, OPEN)),
        (1.5, (0.9, 0.5, OPEN), (0.2, 0.5, OPEN)),
        (1.5, (0.9, 0.0, CLOSED), (0.2, 0.5, OPEN)),
    ]


def rewards_of(env, script):
    """Play a script through env.step; the sum of each seat's rewards."""
    players = [Scripted(script, 0), Scripted(script, 1)]
    obs, _ = env.reset(seed=0)
    total = {"seat_0": 0.0, "seat_1": 0.0}
    while env.agents:
        actions = {a: p.act(obs[a]).action for a, p in zip(env.agents, players, strict=True)}
        obs, rewards, _, _, infos = env.step(actions)
        for i, (agent, player) in enumerate(zip(("seat_0", "seat_1"), players, strict=True)):
            total[agent] += rewards[agent]
            player.observe(Step(infos[agent]["t_s"], i, obs[agent], ()))
    return total


def scripted_env(script, reward_fn):
    seconds = sum(seg[0] for seg in script) + 0.5
    return cocreate_ma.parallel_env(
        duration_s=seconds, ball_start="seat_0", posture_jitter=0.0, reward_fn=reward_fn
    )


def test_a_pass_passed_back_is_rewarded():
    script = (hand_over() + swap_seats(hand_over())) * 2  # four passes, three answer one
    reward = ReciprocatedPass(reward=0.5)
    env = scripted_env(script, reward)
    assert rewards_of(env, script) == {"seat_0": 1.5, "seat_1": 1.5}
    assert reward.count == 3
    assert rewards_of(env, script) == {"seat_0": 1.5, "seat_1": 1.5}  # reset() forgot
    assert reward.count == 3
    assert rewards_of(pickle.loads(pickle.dumps(env)), script) == {"seat_0": 1.5, "seat_1": 1.5}


def test_no_reward_without_a_pass_back_or_without_a_reward_fn():
    single = hand_over()
    assert rewards_of(scripted_env(single, ReciprocatedPass()), single) == {
        "seat_0": 0.0,
        "seat_1": 0.0,
    }
    dropped = hand_over() + swap_seats(dropped_pass())  # the answer falls to the floor
    assert rewards_of(scripted_env(dropped, ReciprocatedPass()), dropped)["seat_0"] == 0.0
    script = (hand_over() + swap_seats(hand_over())) * 2
    assert rewards_of(scripted_env(script, None), script) == {"seat_0": 0.0, "seat_1": 0.0}


@pytest.mark.parametrize(
    ("reward_fn", "match"),
    [
        (lambda state, events: {"seat_0": float("nan")}, "nan.*'seat_0'"),
        (lambda state, events: {"seat_2": 1.0}, "'seat_2'"),
    ],
)
def test_a_bad_reward_is_refused_naming_the_agent(reward_fn, match):
    env = cocreate_ma.parallel_env(duration_s=1, reward_fn=reward_fn)
    env.reset(seed=0)
    with pytest.raises(ValueError, match=match):
        env.step({})


def test_reward_fn_must_be_callable():
    with pytest.raises(TypeError, match="reward_fn must be callable"):
        cocreate_ma.parallel_env(reward_fn=1.0)

"""The PettingZoo environment: conformance, determinism, copies, bad input."""

from __future__ import annotations

import copy
import gc
import pickle

import numpy as np
import pytest
from gymnasium.utils.env_checker import data_equivalence
from pettingzoo.test import api_test, parallel_api_test, parallel_seed_test, render_test

import cocreate_ma
from cocreate_ma.world import observation as layout

pytestmark = pytest.mark.slow


def test_parallel_api():
    parallel_api_test(cocreate_ma.parallel_env(duration_s=60), num_cycles=1000)


def test_aec_api_checks_observations_against_the_space():
    api_test(cocreate_ma.env(duration_s=30), num_cycles=300)


def test_render():
    render_test(lambda render_mode=None: cocreate_ma.env(render_mode=render_mode, duration_s=5))


def test_pettingzoo_seed_test():
    parallel_seed_test(lambda: cocreate_ma.parallel_env(duration_s=5))


def test_registered_with_pettingzoo():
    from pettingzoo import make

    par = make("parallel", cocreate_ma.ENV_ID, duration_s=1)
    aec = make("aec", cocreate_ma.ENV_ID, duration_s=1)
    par.reset(seed=0)
    aec.reset(seed=0)
    assert par.possible_agents == ["seat_0", "seat_1"]
    par.close()
    aec.close()


def rollout(env, seed: int, action_seed: int):
    """A full episode with random actions; everything the env returned."""
    rng = np.random.default_rng(action_seed)
    record = [env.reset(seed=seed)]
    while env.agents:
        actions = {a: rng.uniform(-0.2, 1.2, 3) for a in env.agents}
        record.append(env.step(actions))
    return record


def test_full_episode_is_determined_by_the_seed():
    one = cocreate_ma.parallel_env(duration_s=20)
    two = cocreate_ma.parallel_env(duration_s=20)
    a, b = rollout(one, 7, 1), rollout(two, 7, 1)
    assert len(a) == 20 * 20 + 1
    assert data_equivalence(a, b, exact=True)
    # Reusing one env gives the same again, and another seed differs.
    assert data_equivalence(rollout(one, 7, 1), a, exact=True)
    assert not data_equivalence(rollout(one, 8, 1)[0], a[0])


def test_episode_ends_by_truncation():
    env = cocreate_ma.parallel_env(duration_s=1.0)
    env.reset(seed=0)
    for i in range(20):
        _, rewards, terms, truncs, _ = env.step({a: np.full(3, 0.5) for a in env.agents})
        assert set(rewards.values()) == {0.0} and not any(terms.values())
        assert all(truncs.values()) == (i == 19)
    assert env.agents == []
    with pytest.raises(RuntimeError, match="reset"):
        env.step({})


def test_max_cycles_overrides_duration():
    env = cocreate_ma.parallel_env(max_cycles=3)
    env.reset(seed=0)
    for _ in range(3):
        env.step({})
    assert env.agents == []


def test_observations_lie_in_the_space_and_are_float32():
    env = cocreate_ma.parallel_env(duration_s=10)
    for obs, *_ in rollout(env, 0, 0)[1:]:
        for agent, vec in obs.items():
            assert vec.dtype == np.float32
            assert env.observation_space(agent).contains(vec)


def test_seat_1_sees_the_mirror_image_of_seat_0():
    """Mirrored starts and mirrored actions give swapped observations."""
    left = cocreate_ma.parallel_env(ball_start="seat_0", posture_jitter=0.0, duration_s=4)
    right = cocreate_ma.parallel_env(ball_start="seat_1", posture_jitter=0.0, duration_s=4)
    obs_l, _ = left.reset(seed=0)
    obs_r, _ = right.reset(seed=0)
    rng = np.random.default_rng(0)
    for _ in range(80):
        np.testing.assert_allclose(obs_l["seat_0"], obs_r["seat_1"], atol=1e-4)
        np.testing.assert_allclose(obs_l["seat_1"], obs_r["seat_0"], atol=1e-4)
        a, b = rng.uniform(0, 1, 3), rng.uniform(0, 1, 3)
        obs_l, *_ = left.step({"seat_0": a, "seat_1": b})
        obs_r, *_ = right.step({"seat_0": b, "seat_1": a})
    s_l, s_r = left.state_now, right.state_now
    np.testing.assert_allclose(s_l.ball_pos_m * (1, 1), s_r.ball_pos_m * (-1, 1), atol=1e-4)


def test_observation_fields_have_their_meaning():
    env = cocreate_ma.parallel_env(ball_start="seat_1", posture_jitter=0.0)
    obs, _ = env.reset(seed=0)
    i = layout.INDEX
    assert obs["seat_1"][i["i_hold"]] == 1 and obs["seat_0"][i["other_holds"]] == 1
    np.testing.assert_allclose(obs["seat_0"][layout.OWN_POSTURE], [0.3, 0.5, 0.2], atol=1e-6)
    # The held ball is in front of seat 1's hand: a little further out than its reach.
    assert obs["seat_1"][i["ball_reach"]] > obs["seat_1"][i["own_reach"]]
    assert obs["seat_0"][i["ball_reach"]] > 1.0  # beyond seat 0's own reach


@pytest.mark.parametrize("how", ["pickle", "deepcopy"])
def test_copies_do_not_break_the_original(how):
    env = cocreate_ma.parallel_env(duration_s=10)
    env.reset(seed=0)
    env.step({a: np.full(3, 0.5) for a in env.agents})
    clone = pickle.loads(pickle.dumps(env)) if how == "pickle" else copy.deepcopy(env)
    with pytest.raises(RuntimeError, match="reset"):
        clone.step({})
    clone.reset(seed=0)
    clone.step({a: np.full(3, 0.5) for a in clone.agents})
    del clone
    gc.collect()
    env.step({a: np.full(3, 0.5) for a in env.agents})  # the original still has its server
    assert env.world.connected


def test_supersuit_vector_env():
    import supersuit as ss

    env = cocreate_ma.parallel_env(duration_s=2)
    vec = ss.pettingzoo_env_to_vec_env_v1(env)
    vec = ss.concat_vec_envs_v1(vec, 2, num_cpus=0, base_class="gymnasium")
    obs, _ = vec.reset(seed=0)
    assert obs.shape == (4, len(layout.FIELDS))
    for _ in range(50):
        obs, _rew, _term, _trunc, _ = vec.step(np.full((4, 3), 0.5, dtype=np.float32))
    assert obs.shape == (4, len(layout.FIELDS))
    vec.close()


@pytest.mark.parametrize(
    ("actions", "match"),
    [
        ({"seat_0": [np.nan, 0.5, 0.5]}, "seat_0.*finite.*nan"),
        ({"seat_1": [0.5, np.inf, 0.5]}, "seat_1.*finite.*inf"),
        ({"seat_0": [0.5, 0.5]}, r"seat_0.*shape \(3,\).*\(2,\)"),
        ({"seat_1": 0.5}, r"seat_1.*shape"),
        ({"seat_0": "high"}, "seat_0.*not numeric.*high"),
        ({"seat_2": [0.5, 0.5, 0.5]}, "unknown agent 'seat_2'"),
    ],
)
def test_invalid_actions_name_the_agent_and_the_value(actions, match):
    env = cocreate_ma.parallel_env(duration_s=10)
    env.reset(seed=0)
    before = env.state_now
    with pytest.raises(ValueError, match=match):
        env.step(actions)
    assert env.state_now is before  # nothing happened
    env.step({"seat_0": [0.5, 0.5, 0.5]})  # and the env is still usable


def test_out_of_box_actions_are_clipped():
    env = cocreate_ma.parallel_env(duration_s=10, posture_jitter=0.0)
    env.reset(seed=0)
    for _ in range(30):
        env.step({"seat_0": [5.0, -3.0, 2.0], "seat_1": [0.3, 0.5, 0.2]})
    np.testing.assert_allclose(env.state_now.posture[0], [1.0, 0.0, 1.0], atol=0.01)


@pytest.mark.parametrize(
    ("kwargs", "error"),
    [
        ({"render_mode": "ansi"}, ValueError),
        ({"ball_start": "left"}, ValueError),
        ({"duration_s": 0}, ValueError),
        ({"control_hz": 7}, ValueError),
        ({"gravity": 9.81}, TypeError),
    ],
)
def test_bad_constructor_arguments(kwargs, error):
    with pytest.raises(error):
        cocreate_ma.parallel_env(**kwargs)


def test_rgb_frame_shows_the_scene():
    env = cocreate_ma.parallel_env(render_mode="rgb_array", render_size=(160, 120))
    env.reset(seed=0)
    frame = env.render()
    assert frame.shape == (120, 160, 3) and frame.dtype == np.uint8
    assert len(np.unique(frame.reshape(-1, 3), axis=0)) > 4  # not a blank image


def test_other_hand_reach_is_the_other_hand_in_my_frame():
    env = cocreate_ma.parallel_env(ball_start="middle", posture_jitter=0.0)
    env.reset(seed=0)
    for _ in range(30):
        obs, *_ = env.step({"seat_0": [0.9, 0.5, 0.0], "seat_1": [0.9, 0.5, 0.0]})
    i = layout.INDEX
    # Both fully extended past each other: each sees the other's hand beyond the middle
    # of its own range, and the two views agree by symmetry.
    assert 0.8 < obs["seat_0"][i["other_hand_reach"]] < 1.0
    np.testing.assert_allclose(
        obs["seat_0"][i["other_hand_reach"]], obs["seat_1"][i["other_hand_reach"]], atol=1e-3
    )
    view = layout.View(obs["seat_0"])
    assert view.own_reach == obs["seat_0"][0]
    with pytest.raises(AttributeError, match="no observation field"):
        _ = view.nonsense


def test_step_after_close_asks_for_reset():
    env = cocreate_ma.parallel_env(duration_s=5)
    env.reset(seed=0)
    env.close()
    with pytest.raises(RuntimeError, match="reset"):
        env.step({})
    assert not env.world.connected


@pytest.mark.parametrize("duration", [0.01, float("inf"), float("nan")])
def test_durations_shorter_than_a_step_or_not_finite_are_refused(duration):
    with pytest.raises(ValueError, match="duration_s"):
        cocreate_ma.parallel_env(duration_s=duration)

"""The View's landmarks (middle, floor, held and graspable ball) against the real world."""

from __future__ import annotations

import numpy as np
import pytest

import cocreate_ma
from cocreate_ma.world.config import WorldConfig
from cocreate_ma.world.observation import DEFAULT_GEOMETRY, Geometry, View

pytestmark = pytest.mark.slow

REST = [0.3, 0.5, 0.2]


def hold(env, seat0, seat1, seconds):
    obs = None
    for _ in range(round(seconds * env.world.config.control_hz)):
        obs, *_ = env.step({"seat_0": np.asarray(seat0), "seat_1": np.asarray(seat1)})
    return obs


def test_default_geometry_is_the_default_worlds():
    assert Geometry.of(WorldConfig()) == DEFAULT_GEOMETRY
    assert DEFAULT_GEOMETRY.middle_reach == pytest.approx((1.0 - 0.15) / 0.95)
    assert View(np.zeros(17)).middle_reach == DEFAULT_GEOMETRY.middle_reach
    other = Geometry.of(WorldConfig(seat_distance_m=0.9))
    assert other.middle_reach == pytest.approx((0.9 - 0.15) / 0.95)


def test_a_ball_in_the_middle_is_at_middle_reach_for_both_seats():
    env = cocreate_ma.parallel_env(duration_s=5, ball_start="middle", posture_jitter=0.0)
    env.reset(seed=0)
    obs = hold(env, REST, REST, 1.0)
    for agent in ("seat_0", "seat_1"):
        assert View(obs[agent]).ball_reach == pytest.approx(DEFAULT_GEOMETRY.middle_reach, abs=2e-3)
    env.close()


@pytest.mark.parametrize("hand_reach", [0.0, 0.5, 1.0])
def test_a_held_ball_is_grip_reach_beyond_the_hand(hand_reach):
    env = cocreate_ma.parallel_env(duration_s=5, ball_start="seat_0", posture_jitter=0.0)
    env.reset(seed=0)
    obs = hold(env, [hand_reach, 0.5, 0.8], REST, 1.5)
    mine, theirs = View(obs["seat_0"]), View(obs["seat_1"])
    assert mine.i_hold == 1.0
    assert mine.ball_reach == pytest.approx(mine.own_reach + mine.geometry.grip_reach, abs=0.01)
    low, high = mine.geometry.held_ball_reach
    assert low - 0.01 <= mine.ball_reach <= high + 0.01
    assert mine.ball_on_my_side is (hand_reach < 0.7)
    assert theirs.ball_on_my_side is (hand_reach > 0.9)
    env.close()


def place_ball(env, x_m, seat0_posture):
    cfg = env.world.config
    postures = np.array([seat0_posture, REST])
    env.world.reset(postures, -1, np.array([x_m, cfg.rest_z(x_m)]))


@pytest.mark.parametrize("seat", [0, 1])
def test_a_ball_at_a_wall_is_at_the_floors_end(seat):
    env = cocreate_ma.parallel_env(duration_s=5, ball_start="middle", floor_slope_deg=0.0)
    env.reset(seed=0)
    cfg = env.world.config
    place_ball(env, -cfg.seat_distance_m + cfg.ball_radius_m, REST)
    obs = hold(env, REST, REST, 0.5)
    view = View(obs[f"seat_{seat}"], Geometry.of(cfg))
    ends = view.geometry.floor_reach
    assert view.ball_reach == pytest.approx(ends[seat], abs=0.01)
    assert view.ball_on_my_side is (seat == 0)
    env.close()


@pytest.mark.parametrize("offset_m", [-0.01, 0.01])
def test_the_hand_takes_exactly_the_balls_within_reach(offset_m):
    env = cocreate_ma.parallel_env(duration_s=5, ball_start="middle", floor_slope_deg=0.0)
    env.reset(seed=0)
    cfg = env.world.config
    hand_x = cfg.hand_xz(0, np.array([1.0, 0.0]))[0]
    contact = cfg.hand_radius_m + cfg.ball_radius_m + cfg.touch_margin_m
    open_hand, closed_hand = [1.0, 0.0, 0.0], [1.0, 0.0, 0.8]
    place_ball(env, hand_x + contact + offset_m, open_hand)
    view = View(hold(env, open_hand, REST, 0.1)["seat_0"])
    assert view.i_hold == 0.0
    hold(env, closed_hand, REST, 0.5)
    held = env.state_now.holder == 0
    assert held is (offset_m < 0)
    assert view.ball_within_reach is held
    env.close()

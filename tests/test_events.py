"""Symbolic events from the same scripted motions as the physics tests."""

from __future__ import annotations

import numpy as np
import pytest
from helpers import kinds, run_script
from test_world import CLOSED, OPEN, handover_script, low_roll_script

from cocreate_ma.world.events import KINDS, EventDetector, detect_events

pytestmark = pytest.mark.slow


@pytest.mark.parametrize("giver", [0, 1])
def test_hand_over_is_a_release_and_a_grasp_in_the_same_step(make_env, giver):
    env = make_env(ball_start=f"seat_{giver}")
    env.reset(seed=0)
    events = run_script(env, handover_script(giver))
    (release,) = kinds(events, "release")
    (grasp,) = kinds(events, "grasp")
    assert release.seat == giver and grasp.seat == 1 - giver
    assert release.t_s == grasp.t_s
    assert not kinds(events, "land")
    # The taker carries the ball across the middle, toward its own side.
    assert kinds(events, "cross")[-1].seat == 1 - giver


def test_drop_releases_then_lands_then_bounces(make_env):
    env = make_env(ball_start="seat_0")
    env.reset(seed=0)
    events = run_script(
        env,
        [(0.6, (0.3, 0.9, CLOSED), (0.3, 0.5, OPEN)), (2.0, (0.3, 0.9, OPEN), (0.3, 0.5, OPEN))],
    )
    order = [
        e.kind for e in events if e.subject == "ball" and e.kind in ("release", "land", "bounce")
    ]
    assert order[:3] == ["release", "land", "bounce"]
    assert kinds(events, "release")[0].seat == 0
    assert all(e.x_m < 0 for e in kinds(events, "land"))
    first_land = kinds(events, "land")[0].t_s
    assert not [e for e in kinds(events, "cross") if e.t_s <= first_land]
    # The falling ball turns at the floor (velocity reversal); it then rolls
    # down the valley floor and finally stops in the middle.
    events += run_script(env, [(8.0, (0.3, 0.9, OPEN), (0.3, 0.5, OPEN))])
    ball = [e.kind for e in events if e.subject == "ball"]
    assert "turn" in ball and ball[-1] == "stop"
    assert abs(env.state_now.ball_pos_m[0]) < 0.05


def test_low_release_rolls_and_crosses(make_env):
    env = make_env(ball_start="seat_0")
    env.reset(seed=0)
    events = run_script(env, low_roll_script())
    release = kinds(events, "release")[0]
    roll = kinds(events, "roll_start")[0]
    cross = kinds(events, "cross")[0]
    assert release.t_s <= roll.t_s <= cross.t_s
    assert release.x_m < -0.1  # let go well before the middle
    assert cross.seat == 1 and cross.vx_m_s > 0
    # It never left the floor on the way (it may hop where it hits the far wall).
    assert not [e for e in kinds(events, "land") if e.t_s < cross.t_s + 0.3]


def test_hand_extends_stops_and_turns(make_env):
    env = make_env(ball_start="middle")
    env.reset(seed=0)
    events = run_script(env, [(1.0, (0.9, 0.5, OPEN), (0.3, 0.5, OPEN))])
    hand0 = [e.kind for e in events if e.subject == "seat_0"]
    assert hand0[0] == "extend_start" and "extend_stop" in hand0 and hand0[-1] == "stop"
    assert not [e for e in events if e.subject == "seat_1"]  # seat 1 held still
    # Reverse in mid-motion: a turn, not a stop.
    events = run_script(
        env, [(0.15, (0.1, 0.5, OPEN), (0.3, 0.5, OPEN)), (0.5, (0.9, 0.5, OPEN), (0.3, 0.5, OPEN))]
    )
    hand0 = [e.kind for e in events if e.subject == "seat_0"]
    assert "retract_start" in hand0 and "turn" in hand0
    assert hand0.index("turn") < hand0.index("stop") if "stop" in hand0 else True


def test_offline_detection_equals_online(make_env):
    env = make_env(ball_start="seat_0")
    env.reset(seed=3)
    states = [env.state_now]
    online = []
    rng = np.random.default_rng(0)
    for _ in range(300):
        # A new random target about every half second, otherwise keep the old one.
        action = {"seat_0": rng.uniform(0, 1, 3)} if rng.random() < 0.1 else {}
        if rng.random() < 0.1:
            action["seat_1"] = rng.uniform(0, 1, 3)
        _, _, _, _, info = env.step(action)
        states.append(env.state_now)
        online.extend(info["seat_0"]["events"])
    assert online == detect_events(states)
    assert {e.kind for e in online} <= set(KINDS)


def test_detector_without_a_start_state_emits_nothing_first(make_env):
    env = make_env()
    env.reset(seed=0)
    assert EventDetector().update(env.state_now) == []


@pytest.mark.parametrize("direction", [-1.0, 1.0])
def test_a_ball_starting_in_the_middle_crosses_to_either_side_alike(make_env, direction):
    env = make_env(ball_start="middle")
    env.reset(seed=0)
    env.world.client.resetBaseVelocity(env.world.bodies["ball"], [direction, 0.0, 0.0])
    events = run_script(env, [(1.0, (0.1, 0.9, OPEN), (0.1, 0.9, OPEN))])
    crosses = kinds(events, "cross")
    assert [e.seat for e in crosses] == [0 if direction < 0 else 1]

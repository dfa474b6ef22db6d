"""Physics in the real pybullet world, driven by scripted hand motions."""

from __future__ import annotations

import numpy as np
import pytest
from helpers import kinds, run_script

from cocreate_ma.world.config import WorldConfig

OPEN, CLOSED = 0.0, 0.8


def mirror(script):
    """The same script with the seats' roles swapped."""
    return [(s, a1, a0) for s, a0, a1 in script]


def handover_script(giver: int):
    script = [
        (1.0, (0.9, 0.5, CLOSED), (0.9, 0.5, CLOSED)),  # both reach; taker closes on the ball
        (0.4, (0.9, 0.5, OPEN), (0.9, 0.5, CLOSED)),  # giver lets go
        (1.0, (0.2, 0.5, OPEN), (0.2, 0.5, CLOSED)),  # both pull back
    ]
    return script if giver == 0 else mirror(script)


@pytest.mark.parametrize("giver", [0, 1])
def test_hand_over_from_seat_to_seat(make_env, giver):
    env = make_env(ball_start=f"seat_{giver}")
    env.reset(seed=0)
    taker = 1 - giver
    lowest = np.inf
    for seconds, a0, a1 in handover_script(giver):
        for _ in range(int(seconds * 20)):
            env.step({"seat_0": np.array(a0), "seat_1": np.array(a1)})
            lowest = min(lowest, env.state_now.ball_pos_m[1])
    state = env.state_now
    assert state.holder == taker
    # The ball ends on the taker's side and never came near the floor.
    assert np.sign(state.ball_pos_m[0]) == (1 if taker == 1 else -1)
    assert lowest > 0.3


def test_drop_lands_on_the_droppers_side(make_env):
    env = make_env(ball_start="seat_0")
    env.reset(seed=0)
    events = run_script(
        env,
        [(0.6, (0.3, 0.9, CLOSED), (0.3, 0.5, OPEN)), (2.0, (0.3, 0.9, OPEN), (0.3, 0.5, OPEN))],
    )
    state = env.state_now
    assert state.holder == -1
    assert state.ball_on_floor
    assert state.ball_pos_m[0] < -0.2  # seat 0's side
    assert not kinds(events, "cross")
    assert kinds(events, "land")


def low_roll_script():
    return [
        (0.6, (0.1, 0.0, CLOSED), (0.3, 0.5, OPEN)),  # lower the ball to the floor
        (0.1, (0.9, 0.0, CLOSED), (0.3, 0.5, OPEN)),  # swing forward
        (3.0, (0.9, 0.0, OPEN), (0.3, 0.5, OPEN)),  # let go while moving (grasp ramps down)
    ]


def test_low_release_with_forward_velocity_rolls_across_the_middle(make_env):
    env = make_env(ball_start="seat_0")
    env.reset(seed=0)
    highest = 0.0
    crossed_at = None
    for seconds, a0, a1 in low_roll_script():
        for _ in range(round(seconds * 20)):
            _, _, _, _, _info = env.step({"seat_0": np.array(a0), "seat_1": np.array(a1)})
            state = env.state_now
            if state.holder < 0:
                cfg = env.world.config
                above = state.ball_pos_m[1] - cfg.rest_z(state.ball_pos_m[0])
                highest = max(highest, above)
            if crossed_at is None and state.ball_pos_m[0] > 0.05:
                crossed_at = state
    assert crossed_at is not None, "the ball never crossed the middle"
    assert crossed_at.holder == -1  # it rolled across, nobody carried it
    assert highest < 0.01  # it stayed on the floor
    assert crossed_at.ball_vel_m_s[0] > 0.3
    assert crossed_at.ball_spin_rad_s > 1.0  # rolling, not sliding: spin about +y for +x


def test_closed_hand_away_from_the_ball_grasps_nothing(make_env):
    env = make_env(ball_start="middle")
    env.reset(seed=0)
    run_script(
        env,
        [(1.0, (0.3, 0.5, CLOSED), (0.3, 0.5, OPEN)), (1.0, (0.3, 0.0, CLOSED), (0.3, 0.5, OPEN))],
    )
    assert env.state_now.holder == -1
    assert abs(env.state_now.ball_pos_m[0]) < 0.01  # the ball did not move
    # Contrast: the same closed hand brought to the ball does take it.
    run_script(env, [(1.0, (0.8, 0.0, CLOSED), (0.3, 0.5, OPEN))])
    assert env.state_now.holder == 0


def test_open_hand_never_holds(make_env):
    env = make_env(ball_start="middle")
    env.reset(seed=0)
    run_script(env, [(1.0, (0.8, 0.0, OPEN), (0.3, 0.5, OPEN))])
    assert env.state_now.holder == -1


def test_released_ball_held_overhead_falls_and_bounces(make_env):
    env = make_env(ball_start="seat_1")
    env.reset(seed=0)
    run_script(env, [(0.8, (0.3, 0.5, OPEN), (0.4, 1.0, CLOSED))])
    top = env.state_now.ball_pos_m[1]
    heights = []
    events = []
    for _ in range(40):
        _, _, _, _, info = env.step(
            {"seat_0": np.array((0.3, 0.5, OPEN)), "seat_1": np.array((0.4, 1.0, OPEN))}
        )
        x, z = env.state_now.ball_pos_m
        heights.append(z - env.world.config.rest_z(x))  # above the floor beneath it
        events.extend(info["seat_0"]["events"])
    first_low = int(np.argmax(np.array(heights) < 0.02))
    assert top > 0.8
    assert max(heights[first_low:]) > 0.1  # it came back up after hitting the floor
    assert kinds(events, "land") and kinds(events, "bounce")
    assert kinds(events, "release")[0].seat == 1


def test_full_range_move_finishes_within_one_second(make_env):
    env = make_env(ball_start="middle")
    env.reset(seed=0)
    run_script(env, [(1.0, (0.0, 0.0, OPEN), (1.0, 1.0, OPEN))])
    speeds = []
    for _ in range(20):
        env.step({"seat_0": np.array((1.0, 1.0, 1.0)), "seat_1": np.array((0.0, 0.0, 0.0))})
        speeds.append(np.abs(env.state_now.posture_vel).max())
    p = env.state_now.posture
    np.testing.assert_allclose(p[0], [1.0, 1.0, 1.0], atol=0.02)
    np.testing.assert_allclose(p[1], [0.0, 0.0, 0.0], atol=0.02)
    assert max(speeds) <= env.world.config.hand_speed_limit_per_s + 1e-6


# ----------------------------------------------------------------- the contract
# What the world must keep doing whatever its physics settings: a roll reaches
# the other hand, a toss lands within its reach, a dropped ball can be taken,
# and a closed hand takes a resting ball without pushing it away first.


def reach_of(env, seat, x_m):
    """The reach at which ``seat``'s hand holds a ball whose centre is at ``x_m``."""
    cfg = env.world.config
    sign = 1.0 if seat == 0 else -1.0
    hand_x = x_m - sign * (cfg.hand_radius_m + cfg.ball_radius_m)
    return float(np.clip(cfg.ego_reach_height(seat, np.array([hand_x, 0.0]))[0], 0.0, 1.0))


def take(env, seat):
    """Bring ``seat``'s hand over the resting ball, then down to it closed; the events."""
    reach = reach_of(env, seat, float(env.state_now.ball_pos_m[0]))
    idle = (0.3, 0.6, OPEN)
    over, down = (reach, 0.3, OPEN), (reach, 0.0, CLOSED)
    script = [(1.0, over, idle), (1.0, down, idle)]
    return run_script(env, script if seat == 0 else mirror(script))


def in_reach(env, seat, x_m):
    """Whether a ball at ``x_m`` lies within ``seat``'s reach range."""
    cfg = env.world.config
    return 0.0 <= cfg.ego_reach_height(seat, np.array([x_m, 0.0]))[0] <= 1.0


def settled(env, within_s=15.0):
    """Let the free ball come to rest, both hands high and open; assert it does in time."""
    still = 0
    for _ in range(round(within_s * env.world.config.control_hz)):
        run_script(env, [(0.05, (0.2, 0.6, OPEN), (0.2, 0.6, OPEN))])
        still = still + 1 if np.linalg.norm(env.state_now.ball_vel_m_s) < 0.01 else 0
        if still >= 10:  # half a second at rest
            return
    raise AssertionError(f"the ball did not come to rest within {within_s} s")


def roll_script(catcher):
    """Seat 0 rolls the ball along the floor; seat 1 waits low and closed, or high and open."""
    wait = (0.5, 0.0, CLOSED) if catcher else (0.2, 0.6, OPEN)
    return [
        (0.8, (0.1, 0.0, CLOSED), wait),
        (0.1, (0.9, 0.0, CLOSED), wait),
        (0.3, (0.9, 0.0, OPEN), wait),
        (2.0, (0.3, 0.5, OPEN), wait),
    ]


def test_a_roll_reaches_the_other_hand_and_is_caught(make_env):
    env = make_env(ball_start="seat_0")
    env.reset(seed=0)
    events = run_script(env, roll_script(catcher=True))
    (release,) = kinds(events, "release")
    (grasp,) = kinds(events, "grasp")[-1:]
    assert release.seat == 0 and release.x_m < -0.1
    assert grasp.seat == 1 and grasp.x_m > 0.05 and in_reach(env, 1, grasp.x_m)
    rolled = [e for e in events if release.t_s <= e.t_s <= grasp.t_s]
    assert kinds(rolled, "roll_start") and kinds(rolled, "cross")
    assert not kinds(rolled, "bounce")  # along the floor
    assert env.state_now.holder == 1


def test_a_roll_nobody_catches_comes_to_rest_where_the_other_hand_takes_it(make_env):
    env = make_env(ball_start="seat_0")
    env.reset(seed=0)
    events = run_script(env, roll_script(catcher=False))
    assert max(e.x_m for e in events if e.subject == "ball") > 0.3  # well across
    settled(env)
    assert in_reach(env, 1, float(env.state_now.ball_pos_m[0]))
    take(env, 1)
    assert env.state_now.holder == 1


def toss_script():
    """Seat 0 swings the ball up and forward and lets go on the way."""
    idle = (0.3, 0.6, OPEN)
    return [
        (0.8, (0.2, 0.1, CLOSED), idle),
        (0.25, (0.9, 1.0, CLOSED), idle),
        (0.3, (0.9, 1.0, OPEN), idle),
        (0.5, (0.3, 0.5, OPEN), idle),
    ]


def test_a_toss_lands_within_the_other_hands_reach(make_env):
    env = make_env(ball_start="seat_0")
    env.reset(seed=0)
    events = run_script(env, toss_script())
    (release,) = kinds(events, "release")
    assert release.vz_m_s > 0.3 and release.vx_m_s > 0.3  # up and forward
    land = kinds(events, "land")[0]
    assert land.x_m > 0.05 and in_reach(env, 1, land.x_m)
    flight = [e for e in events if release.t_s <= e.t_s < land.t_s]
    assert not kinds(flight, "grasp")
    settled(env)
    take(env, 1)
    assert env.state_now.holder == 1


@pytest.mark.parametrize("taker", [0, 1])
def test_a_dropped_ball_can_be_taken(make_env, taker):
    env = make_env(ball_start="seat_0")
    env.reset(seed=0)
    events = run_script(
        env,
        [(1.0, (0.7, 0.3, CLOSED), (0.3, 0.6, OPEN)), (0.6, (0.7, 0.3, OPEN), (0.3, 0.6, OPEN))],
    )
    assert kinds(events, "land")
    settled(env)
    assert env.state_now.holder == -1 and in_reach(env, taker, float(env.state_now.ball_pos_m[0]))
    take(env, taker)
    assert env.state_now.holder == taker


@pytest.mark.parametrize("seat", [0, 1])
def test_a_closed_hand_coming_down_on_a_resting_ball_takes_it_without_pushing_it(make_env, seat):
    """From several heights and offsets: some met the ball between two control steps."""
    env = make_env(ball_start="middle")
    cfg = env.world.config
    sign = 1.0 if seat == 0 else -1.0
    idle = (0.2, 0.6, OPEN)
    for start in (0.24, 0.27, 0.36, 0.47, 0.5):
        for dx in (0.0, 0.03, -0.03, 0.06):
            env.reset(seed=0)
            x0 = float(env.state_now.ball_pos_m[0])
            # Above the ball (dx toward the other seat), then straight down, closed.
            reach = float(cfg.ego_reach_height(seat, np.array([x0 + sign * dx, 0.0]))[0])
            script = [(1.0, (reach, start, CLOSED), idle), (1.0, (reach, 0.0, CLOSED), idle)]
            moved, events = 0.0, []
            for seconds, a0, a1 in script if seat == 0 else mirror(script):
                for _ in range(round(seconds * cfg.control_hz)):  # step by step
                    events += run_script(env, [(1 / cfg.control_hz, a0, a1)])
                    if env.state_now.holder < 0:
                        moved = max(moved, abs(float(env.state_now.ball_pos_m[0]) - x0))
            (grasp,) = kinds(events, "grasp")
            assert grasp.seat == seat
            assert not kinds(events, "roll_start"), (start, dx)
            assert moved < 1e-3, (start, dx)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"physics_hz": 240, "control_hz": 7}, "whole multiple"),
        ({"control_hz": 0}, "positive"),
        ({"reach_max_m": 0.9}, "overlap"),
        ({"ball_radius_m": -1.0}, "ball_radius_m"),
    ],
)
def test_config_is_validated(kwargs, match):
    with pytest.raises(ValueError, match=match):
        WorldConfig(**kwargs)


@pytest.mark.slow
def test_bodies_are_looked_up_by_name():
    from cocreate_ma.world.physics import World

    world = World()
    world.reset(np.full((2, 3), 0.5), -1, np.array([0.0, 0.05]))
    assert set(world.bodies) == {"floor", "wall_0", "wall_1", "hand_0", "hand_1", "ball"}
    world.close()
    world.close()  # closing twice is fine


def test_validating_a_scenario_never_imports_the_physics_engine(tmp_path):
    """``cocreate validate`` reads WorldConfig (pure) and builds no world."""
    import subprocess
    import sys

    code = (
        "import sys\n"
        "from cocreate_ma.cli.main import main\n"
        "rc = main(['validate', 'paper_condition_2'])\n"
        "assert rc == 0, rc\n"
        "from cocreate_ma.world.config import WorldConfig\n"
        "WorldConfig(floor_slope_deg=3.0).rest_z(0.2)\n"
        "print('pybullet' in sys.modules)\n"
    )
    done = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, timeout=120, cwd=tmp_path
    )
    assert done.returncode == 0, done.stderr
    assert done.stdout.splitlines()[-1] == "False"
    assert "pybullet build time" not in done.stderr

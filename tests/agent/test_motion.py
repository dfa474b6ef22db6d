"""How the agent carries out an action: glide (default), min_jerk, jump."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np
import pytest
from helpers import kinds, run_script

from cocreate_ma.agent import CoCreationAgent
from cocreate_ma.agent.agent import motion_path
from cocreate_ma.players.contracts import Step
from cocreate_ma.world.events import Event
from cocreate_ma.world.observation import FIELDS

if TYPE_CHECKING:
    from cocreate_ma.environment.parallel import CoCreationEnv


def commands(motion: str) -> tuple[np.ndarray, list[np.ndarray]]:
    agent = CoCreationAgent(preset="fast", motion=motion)
    agent.reset(0)
    obs = np.zeros(len(FIELDS), np.float32)
    obs[0:3] = (0.3, 0.5, 0.2)  # where the hand is at the decision
    out = []
    goal = None
    for k in range(20):  # one decision interval at 20 Hz
        d = agent.act(obs)
        if goal is None:
            goal = agent._grid[int(d.info["action_index"])]
        out.append(np.asarray(d.action))
        agent.observe(Step((k + 1) / 20, 0, obs, ()))
    assert goal is not None
    return goal, out


def test_glide_moves_linearly_to_the_action_over_the_second() -> None:
    goal, out = commands("glide")
    start = np.array([0.3, 0.5, 0.2])
    for k, command in enumerate(out):
        np.testing.assert_allclose(command, start + (k + 1) / 20 * (goal - start), atol=1e-6)
    np.testing.assert_allclose(out[-1], goal, atol=1e-9)


def test_jump_commands_the_action_at_once() -> None:
    goal, out = commands("jump")
    assert all(np.allclose(c, goal) for c in out)


def test_unknown_motion_is_refused() -> None:
    with pytest.raises(ValueError, match="motion"):
        CoCreationAgent(motion="teleport")
    with pytest.raises(ValueError, match="motion"):  # deleted: never measured
        CoCreationAgent(motion="glide_grasp")


def test_min_jerk_follows_the_glide_path_with_a_bell_shaped_speed() -> None:
    goal, out = commands("min_jerk")
    start = np.array([0.3, 0.5, 0.2])
    along = [
        float(np.dot(c - start, goal - start) / np.dot(goal - start, goal - start)) for c in out
    ]
    for command, s in zip(out, along, strict=True):
        np.testing.assert_allclose(command, start + s * (goal - start), atol=1e-6)
    steps = np.diff([0.0, *along])
    assert steps.argmax() in (9, 10)  # fastest mid-move
    assert steps.max() == pytest.approx(1.875 / 20, rel=0.02)
    np.testing.assert_allclose(out[-1], goal, atol=1e-9)


def roll(
    env: CoCreationEnv, motion: str, start_reach: float, action: tuple[float, ...]
) -> list[Event]:
    """Hold the ball low at ``start_reach``, then carry out ``action`` with ``motion``.

    The commands come from the agent's own :func:`motion_path`, one per control
    step as :meth:`CoCreationAgent.act` sends them; seat 1 rests.
    """
    env.reset(seed=0, options={"ball_start": "seat_0"})
    hold, rest = (start_reach, 0.1, 0.9), (0.1, 0.5, 0.1)
    events = run_script(env, [(2.0, hold, rest)])
    hz = env.world.config.control_hz
    for k in range(6 * hz):
        command = motion_path(motion, np.array(hold), np.array(action), min(1.0, (k + 1) / hz))
        events += run_script(env, [(1 / hz, np.clip(command, 0, 1), rest)])
    return events


@pytest.mark.parametrize(
    ("motion", "start_reach", "action"),
    [
        ("glide", 0.3, (0.9, 0.1, 0.3)),
        ("min_jerk", 0.1, (0.9, 0.1, 0.3)),
        ("jump", 0.3, (0.9, 0.1, 0.1)),
    ],
)
def test_the_agent_can_roll_the_ball_across_the_middle(
    make_env: Any, motion: str, start_reach: float, action: tuple[float, ...]
) -> None:
    """The rolling game's half is within the agent's actions (issue 5's rolling study).

    Low release (at most the detector's 0.25 m), a roll, a crossing toward seat
    1, and the ball comes to rest past the middle. With glide only 4 of the
    action pairs from a low hold do this, and the ball stops at most 0.08 m
    past the middle.
    """
    events = roll(make_env(), motion, start_reach, action)
    (release,) = kinds(events, "release")
    assert release.seat == 0 and release.z_m <= 0.25
    assert kinds(events, "roll_start")
    assert any(e.seat == 1 for e in kinds(events, "cross"))
    assert [e for e in kinds(events, "stop") if e.subject == "ball"][-1].x_m > 0.0


def test_a_glide_from_far_back_stops_short_of_the_middle(make_env: Any) -> None:
    events = roll(make_env(), "glide", 0.1, (0.9, 0.1, 0.1))
    assert kinds(events, "release") and kinds(events, "roll_start")
    assert not any(e.seat == 1 for e in kinds(events, "cross"))

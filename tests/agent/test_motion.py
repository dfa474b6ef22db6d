"""How the agent carries out an action: glide (default), glide_grasp, jump."""

from __future__ import annotations

import numpy as np
import pytest

from cocreate_ma.agent import CoCreationAgent
from cocreate_ma.interfaces import Step
from cocreate_ma.observation import FIELDS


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


def test_glide_grasp_moves_the_arm_at_once_and_the_hand_slowly() -> None:
    goal, out = commands("glide_grasp")
    assert all(np.allclose(c[:2], goal[:2]) for c in out)
    np.testing.assert_allclose(out[9][2], 0.2 + 0.5 * (goal[2] - 0.2), atol=1e-6)


def test_unknown_motion_is_refused() -> None:
    with pytest.raises(ValueError, match="motion"):
        CoCreationAgent(motion="teleport")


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

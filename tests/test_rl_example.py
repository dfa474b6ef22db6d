"""The worked RL example trains on the SuperSuit-vectorised env and gets better."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import numpy as np
import pytest

pytestmark = pytest.mark.slow

EXAMPLE = Path(__file__).parent.parent / "examples" / "rl_reach_policy_gradient.py"


def load_example():
    spec = importlib.util.spec_from_file_location("rl_reach_policy_gradient", EXAMPLE)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_policy_gradient_brings_the_hands_to_the_ball():
    history = load_example().train(episodes=20, copies=2, seed=0)
    assert len(history) == 20 and np.all(np.isfinite(history))
    # Before training the hands rest 0.7 m from the ball; after 600 vector steps
    # they are (mostly) at it: 0.13 m is a hand touching the ball.
    assert history[0] < -0.6
    assert np.mean(history[-5:]) > -0.3

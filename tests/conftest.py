"""Shared fixtures."""

from __future__ import annotations

import os
from collections.abc import Iterator

import pytest

os.environ.setdefault("SDL_VIDEODRIVER", "dummy")
os.environ.setdefault("SDL_AUDIODRIVER", "dummy")

import cocreate_ma
from cocreate_ma.environment.parallel import CoCreationEnv


@pytest.fixture
def make_env() -> Iterator[object]:
    """Factory for envs that are closed after the test."""
    made: list[CoCreationEnv] = []

    def factory(**kwargs: object) -> CoCreationEnv:
        kwargs.setdefault("posture_jitter", 0.0)
        env = cocreate_ma.parallel_env(**kwargs)
        made.append(env)
        return env

    yield factory
    for env in made:
        env.close()

"""Shared fixtures, the ``slow`` marker by fixture use, and the fast subset's guard.

``pytest -m "not slow"`` runs the pure tests: none of them needs pybullet
or runs a session, and collecting the test modules imports no pybullet.
With ``COCREATE_BLOCK_PYBULLET=1`` pybullet cannot be imported at all, here
or in any process a test starts, so a test not marked slow that reaches the
physics (or a test module that imports it) fails instead of quietly making
the fast subset slow.
"""

from __future__ import annotations

import os
import sys
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest

os.environ.setdefault("SDL_VIDEODRIVER", "dummy")
os.environ.setdefault("SDL_AUDIODRIVER", "dummy")

#: Modules named pybullet and pybullet_data whose import raises ImportError.
BLOCKED = Path(__file__).parent / "pybullet_blocked"
BLOCKING = os.environ.get("COCREATE_BLOCK_PYBULLET") == "1"

if BLOCKING:
    # First on the path of this process and, through PYTHONPATH, of every
    # process a test starts (a `cocreate` command, a study's workers).
    sys.path.insert(0, str(BLOCKED))
    given = os.environ.get("PYTHONPATH")
    os.environ["PYTHONPATH"] = os.pathsep.join([str(BLOCKED), *([given] if given else [])])

#: Fixtures that make an env (and so load pybullet): a test using one is slow.
SLOW_FIXTURES = frozenset({"make_env"})


@pytest.hookimpl(tryfirst=True)  # before -m deselects by marker
def pytest_collection_modifyitems(items: list[pytest.Item]) -> None:
    for item in items:
        if SLOW_FIXTURES & set(getattr(item, "fixturenames", ())):
            item.add_marker(pytest.mark.slow)


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_makereport(item: pytest.Item, call: pytest.CallInfo[None]) -> Iterator[None]:
    outcome = yield
    report = outcome.get_result()
    # pytest.importorskip("pybullet") would skip quietly: while blocking, that is a failure.
    if BLOCKING and report.skipped and "pybullet" in str(report.longrepr):
        report.outcome = "failed"


@pytest.fixture
def make_env() -> Iterator[Any]:
    """Factory for envs that are closed after the test."""
    import cocreate_ma

    made: list[Any] = []

    def factory(**kwargs: object) -> Any:
        kwargs.setdefault("posture_jitter", 0.0)
        env = cocreate_ma.parallel_env(**kwargs)
        made.append(env)
        return env

    yield factory
    for env in made:
        env.close()


@pytest.fixture
def detectors_restored() -> Iterator[None]:
    """Undo what a test registers as a detector (``--detector``, a study's plugins)."""
    from cocreate_ma import games

    saved = dict(games.DETECTORS)
    yield
    games.DETECTORS.clear()
    games.DETECTORS.update(saved)

"""Scripted hand motions in the real world, shared by the tests."""

from __future__ import annotations

import importlib.util
from collections.abc import Sequence
from pathlib import Path
from types import ModuleType
from typing import TYPE_CHECKING

import numpy as np

from cocreate_ma.players.contracts import Decision
from cocreate_ma.world.events import Event

if TYPE_CHECKING:  # the env loads pybullet: pure tests import these helpers too
    from cocreate_ma.environment.parallel import CoCreationEnv

#: One segment of a script: (seconds, seat_0 target, seat_1 target).
Segment = tuple[float, Sequence[float], Sequence[float]]


def run_script(env: CoCreationEnv, script: Sequence[Segment]) -> list[Event]:
    """Hold each segment's targets for its duration; return every event."""
    events: list[Event] = []
    for seconds, a0, a1 in script:
        steps = round(seconds * env.world.config.control_hz)
        for _ in range(steps):
            _, _, _, _, infos = env.step(
                {"seat_0": np.asarray(a0, np.float32), "seat_1": np.asarray(a1, np.float32)}
            )
            events.extend(infos["seat_0"]["events"])
    return events


def kinds(events: Sequence[Event], kind: str) -> list[Event]:
    """The events of one kind."""
    return [e for e in events if e.kind == kind]


class Script:
    """A scripted other seat: (until_s, target) segments."""

    info_fields = ()

    def __init__(self, *segments):
        self.segments = segments

    def reset(self, seed=None):
        self.t = 0.0

    def act(self, observation):
        target = next((g for t, g in self.segments if self.t < t), self.segments[-1][1])
        return Decision(np.array(target, float))

    def observe(self, step):
        self.t = step.t_s


BENCHMARKS = Path(__file__).resolve().parent.parent / "benchmarks"


def load_benchmark(name: str) -> ModuleType:
    """Import ``benchmarks/<name>.py`` (the folder is not a package)."""
    spec = importlib.util.spec_from_file_location(f"bench_{name}", BENCHMARKS / f"{name}.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module

"""``replay``: plays back one seat of a recorded trajectory."""

from __future__ import annotations

import os

import numpy as np

from cocreate_ma.players.contracts import Decision, Step
from cocreate_ma.record.trajectory import Trajectory


class ReplayPlayer:
    """Sends the actions one seat sent in a recorded session, step by step.

    Replaying a seat against the same seed and the same other player
    reproduces the session; against another player it is an open-loop
    partner that does not respond at all (a useful control). After the
    recording ends it holds the last action.

    Args:
        trajectory: A trajectory directory (or its ``trajectory.parquet``).
        seat: Which recorded seat to play back (0 or 1).
    """

    info_fields: tuple[str, ...] = ("replay_step",)

    def __init__(self, trajectory: str | os.PathLike[str], seat: int = 0) -> None:
        if seat not in (0, 1):
            raise ValueError(f"ReplayPlayer: seat must be 0 or 1, got {seat!r}")
        recorded = Trajectory.load(trajectory)
        columns = [recorded.column(f"seat{seat}_action_{n}") for n in ("reach", "height", "grasp")]
        self.actions = np.stack(columns, axis=1)[1:]  # row 0 is the reset row
        if not len(self.actions):
            raise ValueError(f"ReplayPlayer: {trajectory} has no recorded steps")
        self.source = str(trajectory)
        self.seat = seat
        self.reset(None)

    def reset(self, seed: int | np.random.SeedSequence | None = None) -> None:
        """Start from the first recorded step (a replay uses no randomness)."""
        self._step = 0

    def act(self, observation: np.ndarray) -> Decision:
        """The recorded action of this step."""
        i = min(self._step, len(self.actions) - 1)
        return Decision(self.actions[i].copy(), {"replay_step": float(i)})

    def observe(self, step: Step) -> None:
        """Move on to the next recorded step."""
        self._step += 1

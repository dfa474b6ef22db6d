"""Scripted performances: a game played in the real env from a script of postures.

``perform(script)`` plays a *script* in the real env and returns the
trajectory: a script is a list of segments ``(seconds, seat_0 target,
seat_1 target)``, each target a posture ``(reach, height, grasp)`` held for
that long (grasp :data:`CLOSED` or :data:`OPEN`). Write a game's script for
seat 0 as the initiator; ``perform(script, swap=True)`` plays it with the
seats' roles exchanged. Each seat of a script is a :class:`Scripted` player.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from cocreate_ma.players.contracts import Decision, Step
from cocreate_ma.record.trajectory import Trajectory

#: Grasp targets of a script: a closed hand (holds a ball it touches), an open one.
CLOSED, OPEN = 0.8, 0.0
#: A target posture (reach, height, grasp), ego-centric as in an action.
Posture = tuple[float, float, float]
#: One segment of a script: (seconds, seat_0 target, seat_1 target).
Segment = tuple[float, Posture, Posture]
#: A game's script as a function of its number of cycles.
Game = Callable[[int], Sequence[Segment]]


class Scripted:
    """One seat of a script: holds each segment's target for its duration.

    Args:
        script: The joint script (segments for both seats).
        seat: Which seat's targets to play.
    """

    info_fields = ()

    def __init__(self, script: Sequence[Segment], seat: int) -> None:
        self.ends = np.cumsum([seg[0] for seg in script])
        self.targets = [seg[1 + seat] for seg in script]
        self.t_s = 0.0

    def reset(self, seed: int | np.random.SeedSequence | None = None) -> None:
        """Start the script again (it uses no randomness)."""
        self.t_s = 0.0

    def act(self, observation: np.ndarray) -> Decision:
        """The target of the segment under way (the last one once the script is over)."""
        ends = self.ends
        i = min(int(np.searchsorted(ends, self.t_s + 1e-9, side="right")), len(ends) - 1)
        return Decision(np.array(self.targets[i], dtype=float))

    def observe(self, step: Step) -> None:
        """Keep the time."""
        self.t_s = step.t_s


def swap_seats(script: Sequence[Segment]) -> list[Segment]:
    """The same script with the two seats' roles exchanged."""
    return [(seconds, b, a) for seconds, a, b in script]


def perform(
    script: Sequence[Segment],
    ball_start: str = "seat_0",
    *,
    swap: bool = False,
    seed: int = 0,
    **env_kwargs: Any,
) -> Trajectory:
    """Play a script in the real env (no posture jitter); return its trajectory.

    Args:
        script: Segments ``(seconds, seat_0 target, seat_1 target)``.
        ball_start: Where the ball starts (``"seat_0"``, ``"seat_1"``,
            ``"middle"``), seen from the script as written.
        swap: Play it with the seats' roles exchanged (the ball start too).
        seed: The session's seed.
        **env_kwargs: Further env arguments (e.g. ``floor_slope_deg=0``).

    Returns:
        The trajectory of a session that lasts the script plus half a second.
    """
    import cocreate_ma
    from cocreate_ma.session import run_session

    if swap:
        script = swap_seats(script)
        ball_start = {"seat_0": "seat_1", "seat_1": "seat_0"}.get(ball_start, ball_start)
    seconds = float(sum(seg[0] for seg in script)) + 0.5
    env_kwargs.setdefault("posture_jitter", 0.0)
    env = cocreate_ma.parallel_env(duration_s=seconds, ball_start=ball_start, **env_kwargs)
    try:
        return run_session(env, [Scripted(script, 0), Scripted(script, 1)], seed=seed)
    finally:
        env.close()

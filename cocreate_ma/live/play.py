"""``cocreate play``: a person takes a seat, in real time, in a window.

The person sits in one seat of a scenario (a :class:`~cocreate_ma.live.person.Person`
replaces that seat's player) and faces the scenario's other player. The
session is the ordinary one (:func:`cocreate_ma.session.run_session`), so it
is recorded like any other: the trajectory, its sidecar, ``summary.json``
with the games detected, and ``input_log.jsonl`` beside them.

Two processes keep the time:

- the *session process* (a fresh interpreter) runs the session loop and
  holds each control step until the wall clock reaches its simulated time;
  a slow step (the agent deciding) delays that process only, and it catches
  up on the steps after;
- the *window* (the main thread of this process, as SDL wants) reads input
  events, sends them to the person, and draws the latest recorded state at a
  fixed frame rate, whatever the session is doing. A relay thread hands the
  session's rows over. In one process the agent's numerical work, some of
  which holds the interpreter lock for tens of ms, delayed frames.

The person's events enter the action of the control step at which the
session thread takes them, and the input log records that step; so
``replay_input_log(FILE)`` replays the log without a window, as fast as
the machine goes, and gives the identical trajectory (the same seed and the
same other player are taken from the log).

What a person is told, in the window and on stderr: no game pad found
(before anything starts), the game pad unplugged (the session pauses, the
clock stops, everything is kept; plugging a pad back in goes on), the
window closed (the session stops; what was recorded is kept and the
sidecar's ``status`` is ``"aborted"`` with the reason "the window was
closed at ...").

The session process and the replay are in :mod:`cocreate_ma.live.play_session`,
the window's loop in :mod:`cocreate_ma.live.play_window`; :func:`play` puts them
together.

``PlayOptions.speed`` runs the session that many times faster than real time. It is
for tests and demonstrations: a person cannot play at any pace but 1.
"""

from __future__ import annotations

import math
import multiprocessing
import os
import sys
from collections.abc import Callable
from dataclasses import dataclass, field
from datetime import datetime, timezone
from pathlib import Path

from cocreate_ma import scenario
from cocreate_ma.live.input_map import INPUTS, InputMapping
from cocreate_ma.live.play_session import (
    INPUT_LOG,
    PlayError,
    PlayResult,
    SessionStopped,
    _finish,
    _header,
    _meta,
    replay_input_log,
)
from cocreate_ma.live.play_window import (
    NO_PAD,
    UNPLUGGED,
    _GamesWatcher,
    _Inbox,
    _Live,
    _open_pad,
    _SessionProcess,
    _Window,
    _WindowClock,
    jitter_ms,
    translate,
)
from cocreate_ma.live.viewer import seat_names
from cocreate_ma.record.trajectory import Trajectory, has_trajectory
from cocreate_ma.world.render import Renderer
from cocreate_ma.world.window import load_pygame

__all__ = [
    "INPUT_LOG",
    "NO_PAD",
    "UNPLUGGED",
    "PlayError",
    "PlayOptions",
    "PlayResult",
    "SessionStopped",
    "jitter_ms",
    "play",
    "replay_input_log",
    "translate",
]


@dataclass(frozen=True)
class PlayOptions:
    """The settings of one live play session (:func:`play`).

    Attributes:
        seat: The person's seat (0 left, 1 right).
        input: ``"gamepad"``, ``"keyboard"`` or ``"mouse"``.
        duration_s: Simulated seconds (default: the scenario's).
        out: Run directory (default ``runs/ID-play-seatN-TIMESTAMP``).
        seed: Session seed (default: the scenario's).
        mapping: Controls.
        panel: Show the other player's motiv, ruled and habit and the games
            detected so far beside the scene (the paper's participants did not
            see this: off by default).
        speed: Session seconds per wall second (for tests; a person plays at 1).
        fps: Frames drawn per wall second.
        size: Scene size in pixels (the panel adds to the width).
        pad_required: With ``input="gamepad"``, refuse to start without a pad
            (False lets tests post joystick events without one).
        overwrite: Replace a trajectory already in ``out``.
        before_frame: Called before each frame's events are read with the
            simulated time of the latest recorded step (-1 before the first);
            tests post synthetic events here.
        echo: Where messages for the person go (default: stderr).
    """

    seat: int = 1
    input: str = "keyboard"
    duration_s: float | None = None
    out: str | os.PathLike[str] | None = None
    seed: int | None = None
    mapping: InputMapping = field(default_factory=InputMapping)
    panel: bool = False
    speed: float = 1.0
    fps: float = 30.0
    size: tuple[int, int] = (640, 360)
    pad_required: bool = True
    overwrite: bool = False
    before_frame: Callable[[float], None] | None = None
    echo: Callable[[str], None] | None = None


def play(scenario_name: str | os.PathLike[str], options: PlayOptions | None = None) -> PlayResult:
    """Play a scenario live in a window (see the module docstring).

    Args:
        scenario_name: A scenario name or file.
        options: The session's settings (default: :class:`PlayOptions`'s).

    Raises:
        PlayError: No game pad found, or a bad argument (one line).
    """
    o = options or PlayOptions()
    say = o.echo or (lambda text: print(f"cocreate play: {text}", file=sys.stderr, flush=True))
    if o.input not in INPUTS:
        raise PlayError(f"--input must be one of {', '.join(INPUTS)}, got {o.input!r}")
    if o.seat not in (0, 1):
        raise PlayError(f"--seat must be 0 or 1, got {o.seat}")
    if not (math.isfinite(o.speed) and o.speed > 0) or not (math.isfinite(o.fps) and o.fps > 0):
        raise PlayError(f"speed and fps must be positive, got {o.speed}, {o.fps}")
    spec = scenario.load(scenario_name)
    seed = spec.seed if o.seed is None else int(o.seed)
    run_dir = Path(o.out) if o.out is not None else _default_out(spec.id, o.seat)
    if has_trajectory(run_dir) and not o.overwrite:
        raise PlayError(f"{run_dir} already holds a trajectory: replace it with --force")
    pygame = load_pygame()  # only now: `cocreate play --help` and replays need no SDL
    pygame.init()  # before the window: the pad is looked for first
    window = None
    try:
        pad = _open_pad(pygame) if o.input == "gamepad" else None
        if o.input == "gamepad" and pad is None and o.pad_required:
            raise PlayError(NO_PAD)
        env = spec.make_env(duration_s=o.duration_s)  # for its numbers: never reset here
        hz = env.world.config.control_hz
        run_dir.mkdir(parents=True, exist_ok=True)
        context = multiprocessing.get_context("spawn")  # a fresh interpreter: no SDL, no threads
        shared = _Live(context)
        clock = _WindowClock(o.speed, shared.paused)
        header = _header(spec, o.seat, o.input, o.mapping, seed, env.max_cycles / hz, hz, o.speed)
        header["pad"] = pad.get_name() if pad is not None else None
        names = list(seat_names({"scenario": spec.as_dict()}))
        names[o.seat] = f"person ({o.input})"
        meta = _meta(
            spec, env, o.seat, o.input, o.mapping, o.speed, spec.seats[o.seat].player, names
        )
        renderer = Renderer(env.world.config, o.size, names, duration_s=env.max_cycles / hz)
        job = {
            "scenario_source": spec.source,
            "duration_s": env.max_cycles / hz,
            "seat": o.seat,
            "input": o.input,
            "mapping": o.mapping.as_dict(),
            "seed": seed,
            "speed": o.speed,
            "run_dir": run_dir,
            "meta": meta,
            "header": header,
            "overwrite": o.overwrite,
        }
        session = _SessionProcess(context, job, shared, clock)
        watcher = _GamesWatcher(run_dir, shared) if o.panel else None
        say(
            f"{spec.id}: you are seat {o.seat} ({'right' if o.seat else 'left'}), "
            f"{o.input}; {env.max_cycles / hz:g} s at {hz} Hz; close the window to stop"
        )
        window = _Window(renderer, o.panel, o.size)
        frames = window.run(
            session,
            _Inbox(session.inbox, clock),
            clock,
            shared,
            pad,
            o.input,
            o.pad_required,
            o.fps,
            o.before_frame,
            say,
            names,
            watcher,
        )
    finally:
        if window is not None:
            window.close()
        pygame.quit()
    if shared.error is not None:
        raise PlayError(f"the session failed: {shared.error} (what was recorded is in {run_dir})")
    stopped = shared.stop_reason
    trajectory = Trajectory.load(run_dir)
    result = _finish(trajectory, run_dir, "window closed" if stopped else "complete")
    result.frame_times_s = frames
    result.lag_s = shared.lag_s
    result.input_events = shared.events_used
    if stopped:
        say(f"{stopped}; the record up to then is kept in {run_dir} (sidecar status: aborted)")
    else:
        say(f"session complete: {run_dir}")
    return result


def _default_out(scenario_id: str, seat: int) -> Path:
    stamp = datetime.now(timezone.utc).strftime("%Y%m%d-%H%M%S")  # noqa: UP017 - reads plainly
    return Path("runs") / f"{scenario_id}-play-seat{seat}-{stamp}"

"""``cocreate play``: a person takes a seat, in real time, in a window.

The person sits in one seat of a scenario (a :class:`~cocreate_ma.person.Person`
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
``play(..., input_log=FILE)`` replays the log without a window, as fast as
the machine goes, and gives the identical trajectory (the same seed and the
same other player are taken from the log).

What a person is told, in the window and on stderr: no game pad found
(before anything starts), the game pad unplugged (the session pauses, the
clock stops, everything is kept; plugging a pad back in goes on), the
window closed (the session stops; what was recorded is kept and the
sidecar's ``status`` is ``"aborted"`` with the reason "the window was
closed at ...").

``speed`` runs the session that many times faster than real time. It is
for tests and demonstrations: a person cannot play at any pace but 1.
"""

from __future__ import annotations

import math
import multiprocessing
import os
import queue
import sys
import threading
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from datetime import datetime, timezone
from pathlib import Path
from typing import Any

import numpy as np

from cocreate_ma import games, run_summary, scenario
from cocreate_ma.input_map import INPUTS, InputMapping
from cocreate_ma.person import LiveInput, LoggedInput, Person, seat_label
from cocreate_ma.render import GameSpan, Renderer, seat_names, state_row
from cocreate_ma.trajectory import Trajectory, has_trajectory

INPUT_LOG = "input_log.jsonl"
NO_PAD = (
    "no game pad found: plug one in (any pad SDL knows; a DualShock 3 needs its USB cable "
    "or a paired Bluetooth link) and start again, or play with --input keyboard or --input mouse"
)
UNPLUGGED = (
    "game pad unplugged: the session is paused, everything so far is kept.\n"
    "Plug it back in to go on, or close the window to stop."
)


class PlayError(Exception):
    """Something a person at the window must be told (one line), e.g. no pad found."""


class SessionStopped(Exception):  # noqa: N818 - a stop asked for, not a failure
    """The person closed the window; raised in the session thread to end it."""


@dataclass
class PlayResult:
    """What a play session left behind, and how well it kept time.

    Attributes:
        out: The run directory.
        trajectory: The record (complete, or up to the window's closing).
        status: ``"complete"`` or ``"window closed"``.
        catalogue: The games detected in the record.
        frame_times_s: Wall time of every frame drawn (empty when replayed).
        lag_s: Per control step, how far the session was behind the wall
            clock once the step was done (0 when on time).
        input_events: Input events used by the person.
    """

    out: Path
    trajectory: Trajectory
    status: str
    catalogue: Any
    frame_times_s: list[float] = field(default_factory=list)
    lag_s: list[float] = field(default_factory=list)
    input_events: int = 0


class _Clock:
    """Session seconds: wall seconds since start, times ``speed``, pauses left out."""

    def __init__(self, speed: float) -> None:
        self.speed = speed
        self.origin = time.perf_counter()
        self._paused_at: float | None = None
        self._paused_total = 0.0

    def restart(self) -> None:
        # The session's first row is time 0: setting up the world is not play.
        self.origin = time.perf_counter()

    def wall_s(self) -> float:
        return time.perf_counter() - self.origin

    def session_s(self) -> float:
        now = self._paused_at if self._paused_at is not None else time.perf_counter()
        return (now - self.origin - self._paused_total) * self.speed

    @property
    def paused(self) -> bool:
        return self._paused_at is not None

    def pause(self) -> None:
        if self._paused_at is None:
            self._paused_at = time.perf_counter()

    def resume(self) -> None:
        if self._paused_at is not None:
            self._paused_total += time.perf_counter() - self._paused_at
            self._paused_at = None


def _panel_values(player: Any) -> dict[str, float]:
    """The motiv, ruled and habit of a player's chosen action, if it has any.

    Reads the agent's ``snapshot()`` (every action's values at its latest
    decision, and the chosen ``action``) where the player offers one, else its
    last decision's info; a player with neither gives nothing (the panel says
    so). Read defensively: a panel must never stop a session.
    """
    info: Any = None
    snapshot = getattr(player, "snapshot", None)
    if callable(snapshot):
        try:
            info = snapshot()
        except Exception:
            info = None
    if not isinstance(info, Mapping):
        info = getattr(player, "_decision_info", None)
    if not isinstance(info, Mapping):
        return {}
    chosen = info.get("action")
    out = {}
    for key, value in info.items():
        if not str(key).startswith(("motiv", "ruled", "habit")):
            continue
        try:
            arr = np.asarray(value, dtype=float)
            number = float(arr[int(chosen)]) if arr.ndim == 1 and chosen is not None else float(arr)
        except (TypeError, ValueError, IndexError):
            continue
        out[str(key)] = number
    return out


class _Live:
    """State shared by the window thread, the relay thread and the session process.

    ``stop``, ``paused`` and the stop reason cross to the session process;
    the latest row, the panel's values and the lags come back from it.
    """

    def __init__(self, context: Any) -> None:
        self.lock = threading.Lock()
        self.row: dict[str, Any] | None = None
        self.values: dict[str, float] = {}
        self.stop = context.Event()
        self.paused = context.Event()
        self._reason = context.Array("c", 512)
        self.error: str | None = None
        self.lag_s: list[float] = []
        self.spans: list[GameSpan] = []
        self.events_used = 0

    @property
    def stop_reason(self) -> str:
        """Why the session was stopped ("" if it was not)."""
        return bytes(self._reason.value).decode("utf-8", "replace")

    @stop_reason.setter
    def stop_reason(self, text: str) -> None:
        self._reason.value = text.encode("utf-8")[:511]


class _WindowClock(_Clock):
    """The window's clock: pausing it also pauses the session process."""

    def __init__(self, speed: float, paused: Any) -> None:
        super().__init__(speed)
        self._flag = paused

    def pause(self) -> None:
        super().pause()
        self._flag.set()

    def resume(self) -> None:
        super().resume()
        self._flag.clear()


class _Inbox:
    """The window's side of the person's input: events stamped and sent to the session."""

    def __init__(self, queue: Any, clock: _Clock) -> None:
        self.queue, self.clock = queue, clock

    def put(self, event: Mapping[str, Any]) -> None:
        self.queue.put({"t_s": round(float(self.clock.wall_s()), 6), **event})


def play(
    scenario_name: str | os.PathLike[str],
    *,
    seat: int = 1,
    input: str = "keyboard",
    duration_s: float | None = None,
    out: str | os.PathLike[str] | None = None,
    seed: int | None = None,
    mapping: InputMapping | None = None,
    panel: bool = False,
    speed: float = 1.0,
    fps: float = 30.0,
    size: tuple[int, int] = (640, 360),
    pad_required: bool = True,
    overwrite: bool = False,
    before_frame: Callable[[float], None] | None = None,
    echo: Callable[[str], None] | None = None,
) -> PlayResult:
    """Play a scenario live in a window (see the module docstring).

    Args:
        scenario_name: A scenario name or file.
        seat: The person's seat (0 left, 1 right).
        input: ``"gamepad"``, ``"keyboard"`` or ``"mouse"``.
        duration_s: Simulated seconds (default: the scenario's).
        out: Run directory (default ``runs/ID-play-seatN-TIMESTAMP``).
        seed: Session seed (default: the scenario's).
        mapping: Controls (default :class:`~cocreate_ma.input_map.InputMapping`).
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

    Raises:
        PlayError: No game pad found, or a bad argument (one line).
    """
    say = echo or (lambda text: print(f"cocreate play: {text}", file=sys.stderr, flush=True))
    if input not in INPUTS:
        raise PlayError(f"--input must be one of {', '.join(INPUTS)}, got {input!r}")
    if seat not in (0, 1):
        raise PlayError(f"--seat must be 0 or 1, got {seat}")
    if not (math.isfinite(speed) and speed > 0) or not (math.isfinite(fps) and fps > 0):
        raise PlayError(f"speed and fps must be positive, got {speed}, {fps}")
    spec = scenario.load(scenario_name)
    seed = spec.seed if seed is None else int(seed)
    mapping = mapping or InputMapping()
    run_dir = Path(out) if out is not None else _default_out(spec.id, seat)
    if has_trajectory(run_dir) and not overwrite:
        raise PlayError(f"{run_dir} already holds a trajectory: replace it with --force")
    os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")  # no banner on stdout
    import pygame  # only now: `cocreate play --help` and replays need no SDL

    pygame.init()
    try:
        pad = _open_pad(pygame) if input == "gamepad" else None
        if input == "gamepad" and pad is None and pad_required:
            raise PlayError(NO_PAD)
        env = spec.make_env(duration_s=duration_s)  # for its numbers: never reset here
        hz = env.world.config.control_hz
        run_dir.mkdir(parents=True, exist_ok=True)
        context = multiprocessing.get_context("spawn")  # a fresh interpreter: no SDL, no threads
        shared = _Live(context)
        clock = _WindowClock(speed, shared.paused)
        header = _header(spec, seat, input, mapping, seed, env.max_cycles / hz, hz, speed)
        header["pad"] = pad.get_name() if pad is not None else None
        names = list(seat_names({"scenario": spec.as_dict()}))
        names[seat] = f"person ({input})"
        meta = _meta(spec, env, seat, input, mapping, speed, spec.seats[seat].player, names)
        renderer = Renderer(env.world.config, size, names, duration_s=env.max_cycles / hz)
        job = {
            "scenario_source": spec.source,
            "duration_s": env.max_cycles / hz,
            "seat": seat,
            "input": input,
            "mapping": mapping.as_dict(),
            "seed": seed,
            "speed": speed,
            "run_dir": run_dir,
            "meta": meta,
            "header": header,
            "overwrite": overwrite,
        }
        session = _SessionProcess(context, job, shared, clock)
        watcher = _GamesWatcher(run_dir, shared) if panel else None
        say(
            f"{spec.id}: you are seat {seat} ({'right' if seat else 'left'}), "
            f"{input}; {env.max_cycles / hz:g} s at {hz} Hz; close the window to stop"
        )
        window = _Window(pygame, renderer, panel, size)
        frames = window.run(
            session,
            _Inbox(session.inbox, clock),
            clock,
            shared,
            pad,
            input,
            pad_required,
            fps,
            before_frame,
            say,
            names,
            watcher,
        )
    finally:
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


def replay_input_log(
    path: str | os.PathLike[str],
    *,
    scenario_name: str | os.PathLike[str] | None = None,
    out: str | os.PathLike[str] | None = None,
    overwrite: bool = False,
) -> PlayResult:
    """Replay a recorded ``input_log.jsonl`` without a window: the identical session.

    The seat, input, mapping, seed, duration and scenario come from the log's
    header (and its end line: a session whose window was closed is replayed
    up to the same step). ``scenario_name``, when given, must be the log's.

    Args:
        path: The input log.
        scenario_name: The scenario (default: the one the log names).
        out: Run directory (default: ``replay`` beside the log).
        overwrite: Replace a trajectory already in ``out``.
    """
    logged = LoggedInput(path)
    hdr = logged.header
    name = scenario_name if scenario_name is not None else hdr["scenario_source"]
    spec = scenario.load(name)
    if spec.id != hdr.get("scenario"):
        raise PlayError(
            f"{path} was recorded with scenario {hdr.get('scenario')!r}, not {spec.id!r}"
        )
    hz = float(hdr["control_hz"])
    steps = logged.end.get("steps")
    duration = steps / hz if steps else float(hdr["duration_s"])
    env = spec.make_env(duration_s=duration)
    if env.world.config.control_hz != hz:
        raise PlayError(f"{path}: recorded at {hz:g} Hz, the scenario now runs at a different rate")
    seat = int(hdr["seat"])
    mapping = InputMapping.from_dict(hdr["mapping"])
    person = Person(seat, hdr["input"], mapping, hz, env.world.config, logged)
    players = spec.make_players()
    replaced = spec.seats[seat].player
    players[seat] = person
    names = list(seat_names({"scenario": spec.as_dict()}))
    names[seat] = seat_label(person)
    meta = _meta(spec, env, seat, hdr["input"], mapping, hdr["speed"], replaced, names)
    meta["replay_of"] = str(path)
    run_dir = Path(out) if out is not None else Path(path).parent / "replay"
    from cocreate_ma.session import run_session

    try:
        trajectory = run_session(
            env, players, int(hdr["seed"]), out_dir=run_dir, meta=meta, overwrite=overwrite
        )
    finally:
        env.close()
    result = _finish(trajectory, run_dir, "complete")
    result.input_events = person.events_used
    return result


# ---------------------------------------------------------------------- helpers
def _default_out(scenario_id: str, seat: int) -> Path:
    stamp = datetime.now(timezone.utc).strftime("%Y%m%d-%H%M%S")  # noqa: UP017 - reads plainly
    return Path("runs") / f"{scenario_id}-play-seat{seat}-{stamp}"


def _header(
    spec: scenario.Scenario,
    seat: int,
    input_name: str,
    mapping: InputMapping,
    seed: int,
    duration_s: float,
    hz: float,
    speed: float,
) -> dict[str, Any]:
    from cocreate_ma import __version__

    return {
        "cocreate_ma": __version__,
        "scenario": spec.id,
        "scenario_source": spec.source,
        "seat": seat,
        "input": input_name,
        "mapping": mapping.as_dict(),
        "seed": seed,
        "duration_s": duration_s,
        "control_hz": hz,
        "speed": speed,
    }


def _meta(
    spec: scenario.Scenario,
    env: Any,
    seat: int,
    input_name: str,
    mapping: InputMapping,
    speed: float,
    replaced: str,
    names: Sequence[str],
) -> dict[str, Any]:
    hz = env.world.config.control_hz
    return {
        "scenario": spec.as_dict(),
        "duration_s": env.max_cycles / hz,
        "seat_names": list(names),
        "play": {
            "seat": seat,
            "input": input_name,
            "mapping": mapping.as_dict(),
            "speed": speed,
            "replaces": replaced,
            "input_log": INPUT_LOG,
        },
    }


def _finish(trajectory: Trajectory, run_dir: Path, status: str) -> PlayResult:
    _, catalogue = run_summary.write_summary(trajectory, run_dir, status=status)
    return PlayResult(run_dir, trajectory, status, catalogue)


def _warm_up() -> None:
    """Write one tiny Parquet file before the session's first step.

    The first Parquet write of an interpreter took 1.7 s here (4.5 s on a
    loaded machine), and the session's first flush comes one simulated
    second in: a person would see the world stop. Done beforehand, the
    flush takes a few ms.
    """
    import io

    import pyarrow as pa
    import pyarrow.parquet as pq

    pq.write_table(pa.table({"x": [0.0]}), io.BytesIO())


def _open_pad(pygame: Any) -> Any:
    pygame.joystick.init()
    if pygame.joystick.get_count() == 0:
        return None
    pad = pygame.joystick.Joystick(0)
    pad.init()
    return pad


def _session_main(
    job: dict[str, Any],
    inbox: Any,
    outbox: Any,
    stop: Any,
    paused: Any,
    reason: Any,
) -> None:
    """The session process: the ordinary session loop, each step held to the clock.

    Runs apart from the window, so nothing the other player computes (some
    of the agent's numerical work holds the interpreter lock for tens of ms)
    can delay a frame. Sends each step's row, the panel's values and its lag
    to ``outbox``, then ``("done", info)``.
    """
    from cocreate_ma.session import run_session

    spec = scenario.load(job["scenario_source"])
    env = spec.make_env(duration_s=job["duration_s"])
    hz = env.world.config.control_hz
    mapping = InputMapping.from_dict(job["mapping"])
    clock = _Clock(job["speed"])
    live_input = LiveInput(job["run_dir"] / INPUT_LOG, job["header"], clock.wall_s, inbox)
    seat = job["seat"]
    person = Person(seat, job["input"], mapping, hz, env.world.config, live_input)
    players = spec.make_players()
    players[seat] = person
    other = players[1 - seat]
    steps = [-1]

    def on_step(env_now: Any) -> None:
        t_s = float(env_now.state_now.t_s)
        steps[0] += 1
        if t_s == 0.0:
            clock.restart()
        row = state_row(env_now.state_now)
        values = _panel_values(other)
        while True:
            if stop.is_set():
                why = bytes(reason.value).decode("utf-8", "replace") or "stopped"
                raise SessionStopped(f"{why} at {t_s:.1f} s of {env_now.max_cycles / hz:g} s")
            if paused.is_set():
                clock.pause()
                stop.wait(0.02)
                continue
            clock.resume()
            ahead = t_s - clock.session_s()
            if ahead <= 0:
                break
            stop.wait(min(ahead / clock.speed, 0.02))
        lag = max(0.0, clock.session_s() - t_s) / clock.speed
        outbox.put(("row", row, values, lag))

    info: dict[str, Any] = {"error": None, "stopped": ""}
    _warm_up()
    try:
        run_session(
            env,
            players,
            job["seed"],
            out_dir=job["run_dir"],
            meta=job["meta"],
            on_step=on_step,
            overwrite=job["overwrite"],
        )
        live_input.close(steps[0], "complete")
    except SessionStopped as exc:
        info["stopped"] = str(exc)
        live_input.close(steps[0], str(exc))
    except KeyboardInterrupt:
        info["stopped"] = "interrupted (Ctrl-C)"
        live_input.close(steps[0], info["stopped"])
    except BaseException as exc:  # reported by the window process
        info["error"] = f"{type(exc).__name__}: {exc}"
        live_input.close(max(steps[0], 0), f"error: {info['error']}")
    finally:
        env.close()
        info["events_used"] = person.events_used
        outbox.put(("done", info))


class _SessionProcess:
    """The session process and the thread that relays its rows to the window.

    Offers ``start``, ``is_alive`` and ``join`` (alive until the session's
    last message arrived).
    """

    def __init__(self, context: Any, job: dict[str, Any], shared: _Live, clock: _Clock) -> None:
        self.inbox = context.Queue()
        self.outbox = context.Queue()
        self.shared, self.clock = shared, clock
        self.process = context.Process(
            target=_session_main,
            args=(job, self.inbox, self.outbox, shared.stop, shared.paused, shared._reason),
            name="cocreate-session",
            daemon=True,
        )
        self.relay = threading.Thread(target=self._relay, name="cocreate-relay", daemon=True)

    def start(self) -> None:
        self.process.start()
        self.relay.start()

    def is_alive(self) -> bool:
        return self.relay.is_alive()

    def join(self) -> None:
        self.relay.join()
        self.process.join(timeout=30)

    def _relay(self) -> None:
        shared = self.shared
        while True:
            try:
                message = self.outbox.get(timeout=0.5)
            except queue.Empty:
                if not self.process.is_alive():  # died without a word (killed)
                    shared.error = f"the session process ended (exit code {self.process.exitcode})"
                    return
                continue
            if message[0] == "done":
                info = message[1]
                shared.error = info["error"]
                shared.events_used = int(info["events_used"])
                # The session's word wins: a close that came after its last step is no stop.
                shared.stop_reason = info["stopped"]
                return
            _, row, values, lag = message
            if row["t_s"] == 0.0:
                self.clock.restart()  # the log's times count from the first step
            with shared.lock:
                shared.row, shared.values = row, values
            shared.lag_s.append(lag)


class _GamesWatcher:
    """Detects the games in what was flushed so far, every few seconds (panel only)."""

    def __init__(self, run_dir: Path, shared: _Live, every_s: float = 2.0) -> None:
        self.run_dir, self.shared, self.every_s = run_dir, shared, every_s
        self.done = threading.Event()
        self.thread = threading.Thread(target=self._loop, name="cocreate-games", daemon=True)

    def _loop(self) -> None:
        while not self.done.wait(self.every_s):
            try:
                record = Trajectory.load(self.run_dir)
            except (FileNotFoundError, OSError, ValueError):
                continue
            if len(record) > 1:
                found = games.detect(record).detections
                self.shared.spans = [GameSpan.from_detection(d) for d in found]


class _Window:
    """The window's loop: input events in, frames out, at a fixed rate."""

    def __init__(self, pygame: Any, renderer: Renderer, panel: bool, size: tuple[int, int]):
        self.pg = pygame
        self.renderer = renderer
        self.panel = panel
        width = size[0] + (renderer.panel_width if panel else 0)
        try:
            self.screen = pygame.display.set_mode((width, size[1]))
        except pygame.error as exc:
            raise PlayError(
                f"cannot open a window ({exc}); play needs a display "
                "(or SDL_VIDEODRIVER=dummy to run without one)"
            ) from exc
        pygame.display.set_caption("cocreate play")
        self.status = ""

    def run(
        self,
        session: _SessionProcess,
        live_input: _Inbox,
        clock: _Clock,
        shared: _Live,
        pad: Any,
        input_name: str,
        pad_required: bool,
        fps: float,
        before_frame: Callable[[float], None] | None,
        say: Callable[[str], None],
        names: Sequence[str],
        watcher: _GamesWatcher | None,
    ) -> list[float]:
        pg = self.pg
        frame_s = 1.0 / fps
        times: list[float] = []
        pad_id = pad.get_instance_id() if pad is not None else None
        session.start()
        if watcher is not None:
            watcher.thread.start()
        deadline = time.perf_counter()
        try:
            while session.is_alive():
                if before_frame is not None:
                    with shared.lock:
                        shown_s = float(shared.row["t_s"]) if shared.row is not None else -1.0
                    before_frame(shown_s)
                for event in pg.event.get():
                    pad, pad_id = self._handle(
                        event, live_input, clock, shared, pad, pad_id, input_name, pad_required, say
                    )
                if self._draw(shared, names):  # frames of the session, not of its start
                    times.append(time.perf_counter())
                deadline += frame_s
                wait = deadline - time.perf_counter()
                if wait > 0:
                    time.sleep(wait)
                elif wait < -frame_s:
                    deadline = time.perf_counter()  # behind: drop the lost frames
        except KeyboardInterrupt:
            shared.stop_reason = "interrupted (Ctrl-C)"
            shared.stop.set()
        finally:
            if session.is_alive() and not shared.stop.is_set():
                shared.stop_reason = "the window was closed"
                shared.stop.set()
            session.join()
            if watcher is not None:
                watcher.done.set()
        return times

    def _handle(
        self,
        event: Any,
        live_input: _Inbox,
        clock: _Clock,
        shared: _Live,
        pad: Any,
        pad_id: int | None,
        input_name: str,
        pad_required: bool,
        say: Callable[[str], None],
    ) -> tuple[Any, int | None]:
        pg = self.pg
        translated = translate(pg, event, self.renderer, input_name, pad_id)
        if event.type == pg.QUIT:
            live_input.put({"type": "quit"})
            shared.stop_reason = "the window was closed"
            shared.stop.set()
        elif event.type == pg.JOYDEVICEREMOVED and input_name == "gamepad":
            if pad_id is None or event.instance_id == pad_id:
                live_input.put({"type": "pad_removed", "name": pad.get_name() if pad else ""})
                live_input.put({"type": "pause"})
                clock.pause()
                self.status = UNPLUGGED
                say(UNPLUGGED.replace("\n", " "))
                return None, None
        elif event.type == pg.JOYDEVICEADDED and input_name == "gamepad" and clock.paused:
            try:
                pad = pg.joystick.Joystick(event.device_index)
                pad.init()
                pad_id, name = pad.get_instance_id(), pad.get_name()
            except (pg.error, AttributeError):
                if pad_required:
                    return pad, pad_id
                pad, pad_id, name = None, None, "(virtual)"
            live_input.put({"type": "pad_added", "name": name})
            live_input.put({"type": "resume"})
            clock.resume()
            self.status = ""
            say(f"game pad {name} back: the session goes on")
        elif translated is not None:
            live_input.put(translated)
        return pad, pad_id

    def _draw(self, shared: _Live, names: Sequence[str]) -> bool:
        """Draw the latest recorded state; False while there is none yet."""
        pg = self.pg
        with shared.lock:
            row, values = shared.row, dict(shared.values)
        if row is None:
            return False
        if self.panel:
            self.renderer.games = list(shared.spans)
        lines = _panel_lines(values, shared.spans, names, row) if self.panel else None
        frame = self.renderer.draw(row, status=self.status or None, panel=lines)
        h, w = frame.shape[:2]
        surface = pg.image.frombuffer(frame.tobytes(), (w, h), "RGB")
        self.screen.blit(surface, (0, 0))
        pg.display.flip()
        return True


def _panel_lines(
    values: Mapping[str, float],
    spans: Sequence[GameSpan],
    names: Sequence[str],
    row: Mapping[str, Any],
) -> list[str]:
    lines = ["the other player's chosen action"]
    if values:
        for key in sorted(values, key=lambda k: (not k.startswith("motiv"), k)):
            lines.append(f"  {key:<16} {values[key]:8.3f}")
    else:
        lines.append("  (no motiv / ruled / habit to show)")
    lines.append("")
    lines.append(f"games so far ({len(spans)})")
    for g in spans[-6:]:
        lines.append(f"  {g.game} {g.start_s:.0f}-{g.end_s:.0f} s x{g.cycles}")
    return lines


def translate(
    pygame: Any, event: Any, renderer: Renderer, input_name: str, pad_id: int | None
) -> dict[str, Any] | None:
    """A pygame event as an input-log event, or None if it is not an input.

    Key events give the key's pygame name; joystick events count only from
    the pad in use (any pad while none is open); mouse events only with
    ``input_name == "mouse"``, with the pointer's place in the world.
    """
    t = event.type
    if t in (pygame.KEYDOWN, pygame.KEYUP):
        return {"type": "key", "key": pygame.key.name(event.key), "down": t == pygame.KEYDOWN}
    is_pad = t in (pygame.JOYAXISMOTION, pygame.JOYBUTTONDOWN, pygame.JOYBUTTONUP)
    if is_pad and pad_id is not None and getattr(event, "instance_id", pad_id) != pad_id:
        return None
    if t == pygame.JOYAXISMOTION:
        return {"type": "axis", "axis": int(event.axis), "value": round(float(event.value), 4)}
    if t in (pygame.JOYBUTTONDOWN, pygame.JOYBUTTONUP):
        return {"type": "button", "button": int(event.button), "down": t == pygame.JOYBUTTONDOWN}
    if input_name != "mouse":
        return None
    if t == pygame.MOUSEMOTION:
        x, y = event.pos
        if x >= renderer.size[0]:  # over the panel
            return None
        x_m, z_m = renderer.to_world(float(x), float(y))
        return {"type": "mouse_move", "pos": [int(x), int(y)], "x_m": x_m, "z_m": z_m}
    if t in (pygame.MOUSEBUTTONDOWN, pygame.MOUSEBUTTONUP):
        return {
            "type": "mouse_button",
            "button": int(event.button),
            "down": t == pygame.MOUSEBUTTONDOWN,
        }
    return None


def jitter_ms(times_s: Sequence[float]) -> dict[str, float]:
    """Frame-interval statistics (ms): median, p95, p99, max, and the target's spread."""
    intervals = np.diff(np.asarray(times_s, dtype=float)) * 1000.0
    if not len(intervals):
        return {}
    return {
        "frames": float(len(times_s)),
        "median_ms": float(np.median(intervals)),
        "p95_ms": float(np.percentile(intervals, 95)),
        "p99_ms": float(np.percentile(intervals, 99)),
        "max_ms": float(intervals.max()),
    }

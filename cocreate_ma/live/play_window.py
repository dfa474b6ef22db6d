"""The window side of ``cocreate play``: input events in, frames out, at a fixed rate.

The window runs in the main thread (as SDL wants); a relay thread takes the
session process's rows (:mod:`cocreate_ma.live.play_session`) and hands them to
the window, which draws the latest one whatever the session is doing.
"""

from __future__ import annotations

import queue
import threading
import time
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from cocreate_ma import games
from cocreate_ma.live.play_session import PlayError, _Clock, _session_main
from cocreate_ma.record.trajectory import Trajectory
from cocreate_ma.world.render import GameSpan, Renderer
from cocreate_ma.world.window import Window, load_pygame

NO_PAD = (
    "no game pad found: plug one in (any pad SDL knows; a DualShock 3 needs its USB cable "
    "or a paired Bluetooth link) and start again, or play with --input keyboard or --input mouse"
)
UNPLUGGED = (
    "game pad unplugged: the session is paused, everything so far is kept.\n"
    "Plug it back in to go on, or close the window to stop."
)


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


def _open_pad(pygame: Any) -> Any:
    pygame.joystick.init()
    if pygame.joystick.get_count() == 0:
        return None
    pad = pygame.joystick.Joystick(0)
    pad.init()
    return pad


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
    """The play window's loop: input events in, frames out, at a fixed rate.

    Raises:
        PlayError: No window can be opened (no display).
    """

    def __init__(self, renderer: Renderer, panel: bool, size: tuple[int, int]):
        self.renderer = renderer
        self.panel = panel
        width = size[0] + (renderer.panel_width if panel else 0)
        pygame = load_pygame()
        try:
            self.window = Window((width, size[1]), "cocreate play")
        except pygame.error as exc:
            raise PlayError(
                f"cannot open a window ({exc}); play needs a display "
                "(or SDL_VIDEODRIVER=dummy to run without one)"
            ) from exc
        self.pg: Any = self.window.pygame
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
                for event in self.window.events():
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

    def close(self) -> None:
        """Close the window."""
        self.window.close()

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
        with shared.lock:
            row, values = shared.row, dict(shared.values)
        if row is None:
            return False
        if self.panel:
            self.renderer.games = list(shared.spans)
        lines = _panel_lines(values, shared.spans, names, row) if self.panel else None
        self.window.show(self.renderer.draw(row, status=self.status or None, panel=lines))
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

"""``person``: a person in a seat, at a game pad, the keyboard or the mouse.

A :class:`Person` is a :class:`~cocreate_ma.players.contracts.Player` like any
other, so a session with a person is recorded like any other. Its input
comes from an *input source*: :class:`LiveInput` (events a window sends
while a person plays, written to ``input_log.jsonl`` as they are used) or
:class:`LoggedInput` (such a log read back: the same events at the same
steps, so the same seed gives the identical trajectory, without a window).

The controls, as in the paper (details and defaults in
:mod:`cocreate_ma.live.input_map`):

- the stick or the arrow keys move the hand in the sagittal plane (screen
  left / right and up / down; the seat's reach and height), at
  ``speed_per_s`` for a full deflection or a held key; with the mouse the
  hand goes to the pointer, within its range;
- while a grasp control is held, the commanded grasp ramps toward 0.8 at
  ``grasp_rate_per_s``, and toward 0.2 once it is let go (the world's own
  ramp follows the command; above 0.5 the hand is closed).

Everything the person does is a function of the events and of the control
step each was used at: no wall clock enters a decision.

``input_log.jsonl`` has one JSON object a line. The first is the header
(``"type": "header"``: seat, input, mapping, control rate, scenario, seed);
then each input event with ``t_s`` (wall seconds since the session began,
pauses included), ``step`` (the control step whose action it entered first)
and its fields: ``key`` (``key``, ``down``), ``axis`` (``axis``, ``value``),
``button`` (``button``, ``down``), ``mouse_move`` (``pos`` in pixels and
``x_m``, ``z_m`` in the world), ``mouse_button`` (``button``, ``down``),
``pad_added`` / ``pad_removed`` (``name``), ``pause`` / ``resume``,
``quit``. The last line is ``"type": "end"`` with ``steps`` (control steps
recorded) and ``reason``.
"""

from __future__ import annotations

import json
import os
import queue
import threading
from collections.abc import Mapping
from pathlib import Path
from typing import Any, Protocol

import numpy as np

from cocreate_ma.live.input_map import INPUTS, InputMapping, InputState
from cocreate_ma.players.contracts import Decision, Step
from cocreate_ma.world.config import WorldConfig

#: The grasp command while a grasp control is held, and while it is not.
PRESSED, RELEASED = 0.8, 0.2
#: Where a person's hand starts (the env's reset posture).
START = (0.3, 0.5)


class InputSource(Protocol):
    """Where a person's input events come from."""

    def take(self, step: int) -> list[dict[str, Any]]:
        """The events to use for the action of control step ``step``, in order."""
        ...


class LiveInput:
    """Events from a live window, logged as they are used.

    The window's thread calls :meth:`put`; the session's thread calls
    :meth:`take` once per control step and writes each event it takes to
    the log with that step. Events never taken (after the last step) are
    written by :meth:`close` with ``"step": null``.

    Args:
        log_path: Where to write ``input_log.jsonl``; None for no log.
        header: The header line's content.
        clock: A function giving the wall seconds since the session began.
        events: The queue events arrive on (default: a new in-process queue).
    """

    def __init__(
        self,
        log_path: str | os.PathLike[str] | None,
        header: Mapping[str, Any],
        clock: Any,
        events: Any = None,
    ) -> None:
        # Any queue with put and get_nowait: a multiprocessing one when the
        # window is in another process.
        self._queue: Any = queue.SimpleQueue() if events is None else events
        self._clock = clock
        self._lock = threading.Lock()
        self._file: Any = None
        if log_path is not None:
            # Open for the whole session, closed by close(): a context manager cannot span it.
            self._file = Path(log_path).open("w", encoding="utf-8")  # noqa: SIM115
            self._write({"type": "header", **header})
        self.count = 0

    def put(self, event: Mapping[str, Any]) -> None:
        """Queue one event, stamped with the wall clock (any thread)."""
        self._queue.put({"t_s": round(float(self._clock()), 6), **event})

    def take(self, step: int) -> list[dict[str, Any]]:
        """Every event queued since the last call, logged with ``step``."""
        taken = []
        while True:
            try:
                event = self._queue.get_nowait()
            except queue.Empty:
                break
            event = {"t_s": event.pop("t_s"), "step": step, **event}
            taken.append(event)
            self._write(event)
        if taken and self._file is not None:
            self._file.flush()
        self.count += len(taken)
        return taken

    def close(self, steps: int, reason: str) -> None:
        """Log the events never used and the end line; close the log."""
        while True:
            try:
                event = self._queue.get_nowait()
            except queue.Empty:
                break
            self._write({"t_s": event.pop("t_s"), "step": None, **event})
        self._write({"type": "end", "steps": int(steps), "reason": reason})
        if self._file is not None:
            self._file.close()
            self._file = None

    def _write(self, line: Mapping[str, Any]) -> None:
        with self._lock:
            if self._file is not None:
                self._file.write(json.dumps(line, sort_keys=False) + "\n")


class LoggedInput:
    """The events of a recorded ``input_log.jsonl``, at the steps they were used.

    Args:
        path: The log file.

    Attributes:
        header: The log's header line.
        end: The log's end line ({} if the log has none: a killed session).
    """

    def __init__(self, path: str | os.PathLike[str]) -> None:
        self.path = Path(path)
        lines = [json.loads(t) for t in self.path.read_text().splitlines() if t.strip()]
        if not lines or lines[0].get("type") != "header":
            raise ValueError(f"{path}: not an input log (no header line)")
        self.header: dict[str, Any] = lines[0]
        self.end: dict[str, Any] = next((x for x in lines if x.get("type") == "end"), {})
        self._by_step: dict[int, list[dict[str, Any]]] = {}
        for event in lines[1:]:
            if event.get("step") is not None:
                self._by_step.setdefault(int(event["step"]), []).append(event)

    def take(self, step: int) -> list[dict[str, Any]]:
        """The events recorded as used at ``step``."""
        return list(self._by_step.get(step, ()))


class Person:
    """A person at a game pad, the keyboard or the mouse (see the module doc).

    Args:
        seat: The seat the person sits in (0 left, 1 right): screen
            directions become reach by it.
        input: ``"gamepad"``, ``"keyboard"`` or ``"mouse"`` (recorded; the
            keyboard works in every mode, the pointer only with ``"mouse"``).
        mapping: Controls and speeds (default :class:`InputMapping`), or
            its fields as a dict.
        control_hz: The scenario's control rate (the step the ramps use).
        world: The world's geometry (to place the hand at the mouse pointer).
        source: Where events come from; None: no input (the person sits still).
    """

    info_fields: tuple[str, ...] = ("grasp_held", "input_events")

    def __init__(
        self,
        seat: int = 1,
        input: str = "keyboard",
        mapping: InputMapping | Mapping[str, Any] | None = None,
        control_hz: float = 20.0,
        world: WorldConfig | None = None,
        source: InputSource | None = None,
    ) -> None:
        if seat not in (0, 1):
            raise ValueError(f"Person: seat must be 0 or 1, got {seat!r}")
        if input not in INPUTS:
            raise ValueError(f"Person: input must be one of {INPUTS}, got {input!r}")
        if not control_hz > 0:
            raise ValueError(f"Person: control_hz must be positive, got {control_hz}")
        if mapping is None:
            mapping = InputMapping()
        elif not isinstance(mapping, InputMapping):
            mapping = InputMapping.from_dict(mapping)
        self.seat = seat
        self.input = input
        self.control_hz = float(control_hz)
        self._mapping = mapping
        self._world = world or WorldConfig()
        self._source = source
        self.reset(None)

    @property
    def live(self) -> bool:
        """Whether a person is playing now (events from a window, not a log).

        A session that resumes cannot ask a person to play the recorded
        steps again: it replays their recorded actions and lets them take
        over, from where the hand is, at the first new step
        (:func:`cocreate_ma.session.run_session`).
        """
        return isinstance(self._source, LiveInput)

    @property
    def mapping(self) -> InputMapping:
        """The controls in use."""
        return self._mapping

    def reset(self, seed: int | np.random.SeedSequence | None = None) -> None:
        """Start from the env's reset posture with nothing held (a person draws no numbers)."""
        self._state = InputState(self._mapping)
        self._target = np.array(START, dtype=float)
        self._grasp = RELEASED
        self._step = 0
        self._first = True
        self.events_used = 0

    def act(self, observation: np.ndarray) -> Decision:
        """Fold in this step's events; move the target and ramp the grasp."""
        events = self._source.take(self._step) if self._source is not None else []
        for event in events:
            self._state.apply(event)
        self.events_used += len(events)
        if self._first:
            # Start from where the hand really is (the reset jitters it), grasp included.
            own = np.asarray(observation, dtype=float)
            self._target = np.clip(own[:2].astype(float), 0.0, 1.0)
            self._grasp = float(own[2])
            self._first = False
        dt = 1.0 / self.control_hz
        m = self._mapping
        sign = 1.0 if self.seat == 0 else -1.0  # screen right is seat 1's retreat
        if self.input == "mouse" and self._state.pointer_m is not None:
            xz = np.asarray(self._state.pointer_m, dtype=float)
            self._target = np.clip(self._world.ego_reach_height(self.seat, xz), 0.0, 1.0)
        elif self.input == "gamepad" and m.mode == "position":
            right, up = self._state.stick()
            kx, ky = self._state.key_direction()
            if kx or ky:  # keys still nudge, at their speed
                self._target += m.speed_per_s * dt * np.array([sign * kx, ky])
            else:
                self._target = np.array([0.5 + 0.5 * sign * right, 0.5 + 0.5 * up])
        else:
            right, up = self._state.stick() if self.input == "gamepad" else (0.0, 0.0)
            kx, ky = self._state.key_direction()
            vx, vy = max(-1.0, min(1.0, right + kx)), max(-1.0, min(1.0, up + ky))
            self._target += m.speed_per_s * dt * np.array([sign * vx, vy])
        self._target = np.clip(self._target, 0.0, 1.0)
        held = self._state.grasp_held()
        goal = PRESSED if held else RELEASED
        step_g = m.grasp_rate_per_s * dt
        self._grasp += min(max(goal - self._grasp, -step_g), step_g)
        self._step += 1
        action = np.array([self._target[0], self._target[1], self._grasp])
        return Decision(action, {"grasp_held": float(held), "input_events": float(len(events))})

    def observe(self, step: Step) -> None:
        """A person sees the window; nothing to learn here."""


def seat_label(person: Person) -> str:
    """What the window and videos call a person's seat."""
    return f"person ({person.input})"

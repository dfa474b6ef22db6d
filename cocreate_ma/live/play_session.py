"""The session side of ``cocreate play``: the session process, and the windowless replay.

:func:`_session_main` runs in the session process (see :mod:`cocreate_ma.live.play`):
the ordinary session (:func:`cocreate_ma.session.run_session`) with the
person in one seat, each control step held until the wall clock reaches its
simulated time. :func:`replay_input_log` plays a recorded input log again,
without a window and as fast as the machine goes, and gives the identical
trajectory.
"""

from __future__ import annotations

import os
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from cocreate_ma import scenario
from cocreate_ma.live.input_map import InputMapping
from cocreate_ma.live.person import LiveInput, LoggedInput, Person, seat_label
from cocreate_ma.live.viewer import seat_names
from cocreate_ma.players.contracts import TakesSnapshots
from cocreate_ma.record.trajectory import Trajectory
from cocreate_ma.reports import run_summary
from cocreate_ma.world.render import state_row

INPUT_LOG = "input_log.jsonl"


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

    Reads the player's snapshot (:class:`~cocreate_ma.players.contracts.TakesSnapshots`:
    every action's values at its latest decision, and the chosen ``action``);
    a player without one, or before its first decision, gives nothing (the
    panel says so). Read defensively: a panel must never stop a session.
    """
    info: Any = None
    if isinstance(player, TakesSnapshots):
        try:
            info = player.snapshot()
        except Exception:
            info = None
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
    from cocreate_ma.session import SessionOptions, run_session

    options = SessionOptions(out_dir=run_dir, meta=meta, overwrite=overwrite)
    try:
        trajectory = run_session(env, players, int(hdr["seed"]), options)
    finally:
        env.close()
    result = _finish(trajectory, run_dir, "complete")
    result.input_events = person.events_used
    return result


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
    from cocreate_ma.session import SessionOptions, run_session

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
        options = SessionOptions(
            out_dir=job["run_dir"], meta=job["meta"], on_step=on_step, overwrite=job["overwrite"]
        )
        run_session(env, players, job["seed"], options)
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

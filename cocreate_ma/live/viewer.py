"""``cocreate replay``: look at a recorded run again, from its records alone.

Nothing is simulated: the frames are drawn from the trajectory's rows by
:mod:`cocreate_ma.world.render`, with the games detected in the record as
captions. A run is shown in a window at its real pace (times ``speed``), or
written to a GIF or MP4 file frame by frame (memory stays flat whatever the
length; a progress bar on stderr).

In the window: space pauses and goes on, the left and right arrow keys jump
5 s back and forward, closing the window (or q) ends the replay.
"""

from __future__ import annotations

import math
import os
import time
from collections.abc import Callable, Iterator, Mapping, Sequence
from pathlib import Path
from typing import Any

from cocreate_ma.record.trajectory import Trajectory
from cocreate_ma.reports import run_summary
from cocreate_ma.world import render
from cocreate_ma.world.config import WorldConfig
from cocreate_ma.world.window import Window

#: Seconds a left / right arrow key jumps.
JUMP_S = 5.0


def seat_names(meta: Mapping[str, Any]) -> tuple[str, str]:
    """Each seat's name for its label, from a trajectory's sidecar.

    ``meta["seat_names"]`` wins (``cocreate play`` writes it); else the
    scenario's player alias (with its preset, if any); else the player's class.
    """
    given = meta.get("seat_names")
    if isinstance(given, Sequence) and len(given) == 2:
        return str(given[0]), str(given[1])
    names = []
    seats = (meta.get("scenario") or {}).get("seats") or {}
    players = meta.get("players") or [{}, {}]
    for s in (0, 1):
        seat = seats.get(f"seat_{s}") or {}
        name = str(seat.get("player") or str(players[s].get("class", "")).rpartition(":")[2])
        preset = (seat.get("params") or {}).get("preset")
        names.append(f"{name} ({preset})" if preset else name)
    return names[0], names[1]


def renderer_for(
    trajectory: Any, size: tuple[int, int] = (640, 360), with_games: bool = True
) -> render.Renderer:
    """A renderer for a recorded trajectory: its world, seat names and games.

    Args:
        trajectory: A :class:`~cocreate_ma.record.trajectory.Trajectory`.
        size: Frame size in pixels.
        with_games: Run the game detectors on the record for the captions.
    """
    meta = trajectory.meta
    world = (meta.get("env") or {}).get("world")
    config = WorldConfig(**world) if world else WorldConfig()
    spans: list[render.GameSpan] = []
    if with_games and len(trajectory) > 1:
        from cocreate_ma import games

        spans = [render.GameSpan.from_detection(d) for d in games.detect(trajectory).detections]
    duration = meta.get("duration_s")
    return render.Renderer(
        config,
        size,
        seat_names(meta),
        spans,
        duration_s=float(duration) if duration is not None else None,
    )


def iter_rows(trajectory: Any, every: int = 1, chunk: int = 2000) -> Iterator[dict[str, Any]]:
    """Every ``every``-th row of a trajectory with the columns a frame reads.

    Rows are converted a chunk at a time, so a long record never exists
    twice in memory as Python objects.
    """
    every = max(1, int(every))
    table = trajectory.table.select(list(render.ROW_COLUMNS))
    for start in range(0, table.num_rows, chunk):
        part = table.slice(start, chunk).to_pylist()
        first = (-start) % every
        yield from part[first::every]


def write_run_video(
    run: str | os.PathLike[str] | Trajectory,
    path: str | os.PathLike[str],
    *,
    fps: float = 10.0,
    size: tuple[int, int] = (640, 360),
    speed: float = 1.0,
    start_s: float = 0.0,
    end_s: float = math.inf,
    progress: bool = False,
) -> int:
    """Write a recorded run as a GIF or MP4 (by ``path``'s suffix); return the frame count.

    Args:
        run: A run directory, its ``trajectory.parquet``, or a loaded trajectory.
        path: The video file (``.gif`` or ``.mp4``).
        fps: Frames per second of the video.
        size: Frame size in pixels.
        speed: Simulated seconds per video second.
        start_s: Simulated time of the first frame (a clip).
        end_s: Simulated time after which no frame is drawn.
        progress: Show a progress bar on stderr.
    """
    trajectory = run if isinstance(run, Trajectory) else Trajectory.load(run)
    renderer = renderer_for(trajectory, size)
    every = max(1, round(renderer.config.control_hz / (fps * speed)))
    picked = (row for row in iter_rows(trajectory, every) if start_s <= row["t_s"] <= end_s)
    span = min(end_s, float(trajectory.column("t_s")[-1])) - max(start_s, 0.0)
    total = max(0, math.floor(span * renderer.config.control_hz / every) + 1)
    stream = (renderer.draw(row) for row in picked)
    return run_summary.write_video(Path(path), stream, fps, total=total, progress=progress)


def view(
    run: str | os.PathLike[str] | Trajectory,
    *,
    speed: float = 1.0,
    fps: float = 30.0,
    size: tuple[int, int] = (640, 360),
    before_frame: Callable[[float], None] | None = None,
) -> list[float]:
    """Show a recorded run in a window at ``speed`` times its real pace.

    Args:
        run: A run directory, its ``trajectory.parquet``, or a loaded trajectory.
        speed: Simulated seconds per wall second.
        fps: Frames per wall second (at most one per recorded row).
        size: Window size in pixels.
        before_frame: Called with the wall seconds since start before each
            frame's events are read (tests post synthetic events here).

    Returns:
        The wall time of every frame drawn.
    """
    if not (math.isfinite(speed) and speed > 0):
        raise ValueError(f"speed must be positive, got {speed}")
    trajectory = run if isinstance(run, Trajectory) else Trajectory.load(run)
    renderer = renderer_for(trajectory, size)
    rows = list(iter_rows(trajectory))
    if not rows:
        return []
    end_s = float(rows[-1]["t_s"])
    hz = renderer.config.control_hz
    caption = f"cocreate replay: {trajectory.meta.get('scenario', {}).get('id', '')}"
    with Window(size, caption) as window:
        return _loop(window, renderer, rows, end_s, hz, speed, fps, before_frame)


def _loop(
    window: Window,
    renderer: render.Renderer,
    rows: list[dict[str, Any]],
    end_s: float,
    hz: float,
    speed: float,
    fps: float,
    before_frame: Callable[[float], None] | None,
) -> list[float]:
    pygame = window.pygame
    start = time.perf_counter()
    t_s, paused = 0.0, False
    last = start
    times: list[float] = []
    while t_s <= end_s:
        now = time.perf_counter()
        if not paused:
            t_s += (now - last) * speed
        last = now
        if before_frame is not None:
            before_frame(now - start)
        for event in window.events():
            if event.type == pygame.QUIT or (
                event.type == pygame.KEYDOWN and event.key in (pygame.K_q, pygame.K_ESCAPE)
            ):
                return times
            if event.type == pygame.KEYDOWN and event.key == pygame.K_SPACE:
                paused = not paused
            elif event.type == pygame.KEYDOWN and event.key in (pygame.K_LEFT, pygame.K_RIGHT):
                jump = JUMP_S if event.key == pygame.K_RIGHT else -JUMP_S
                t_s = min(max(t_s + jump, 0.0), end_s)
        row = rows[min(len(rows) - 1, round(t_s * hz))]
        window.show(renderer.draw(row, status="paused (space goes on)" if paused else None))
        times.append(time.perf_counter())
        if t_s >= end_s:
            break
        wait = 1.0 / fps - (time.perf_counter() - now)
        if wait > 0:
            time.sleep(wait)
    return times

"""Frame-time jitter of ``cocreate play`` while the other player decides.

Plays a scenario in the real play loop (:func:`cocreate_ma.live.play.play`, SDL's
dummy video driver: the frames are drawn and flipped as in a window, only
not shown) with a scripted person at the keyboard: every 2 s of session
time it reaches out for 0.6 s holding the grasp key, then comes back and
lets go. The session thread runs the scenario's other player (by default
``paper_condition_2``: the co-creation agent, fast habituation, the
default dense memory) at the scenario's control rate, in real time.

Prints one JSON line: the frame rate asked for, the frame intervals
(median, p95, p99, max, in ms), how far the session fell behind the wall
clock after a step (median, p99, max, ms), the renderer's own cost per frame,
and the control rate and the other player.

Run: ``python benchmarks/frame_jitter.py [--seconds 30] [--scenario NAME] [--fps 30]``.
"""

from __future__ import annotations

import argparse
import json
import os
import tempfile
import time
from typing import Any

import numpy as np

os.environ.setdefault("SDL_VIDEODRIVER", "dummy")
os.environ.setdefault("SDL_AUDIODRIVER", "dummy")


def _script() -> Any:
    import pygame

    held = {"left": False, "space": False}

    def before_frame(t_s: float) -> None:
        if t_s < 0:
            return
        phase = t_s % 2.0
        want = {"left": phase < 0.6, "space": 0.3 < phase < 1.2}
        for name, key in (("left", pygame.K_LEFT), ("space", pygame.K_SPACE)):
            if want[name] != held[name]:
                kind = pygame.KEYDOWN if want[name] else pygame.KEYUP
                pygame.event.post(pygame.event.Event(kind, key=key))
                held[name] = want[name]

    return before_frame


def run(
    seconds: float = 30.0, scenario: str = "paper_condition_2", fps: float = 30.0
) -> dict[str, Any]:
    """Play ``seconds`` of ``scenario`` in seat 1 with the scripted person; the numbers."""
    from cocreate_ma import scenario as scenarios
    from cocreate_ma.live import play, viewer
    from cocreate_ma.world import render

    spec = scenarios.load(scenario)
    with tempfile.TemporaryDirectory() as tmp:
        result = play.play(
            scenario,
            play.PlayOptions(
                seat=1,
                duration_s=seconds,
                out=tmp,
                fps=fps,
                before_frame=_script(),
                echo=lambda _: None,
            ),
        )
        rows = list(viewer.iter_rows(result.trajectory))
    frames = play.jitter_ms(result.frame_times_s)
    lag_ms = np.asarray(result.lag_s) * 1000.0
    renderer = render.Renderer()
    start = time.perf_counter()
    for row in rows[:100]:
        renderer.draw(row)
    draw_ms = (time.perf_counter() - start) / max(1, len(rows[:100])) * 1000.0
    return {
        "scenario": scenario,
        "other_player": spec.seats[0].player,
        "other_params": dict(spec.seats[0].params),
        "control_hz": result.trajectory.meta["env"]["world"]["control_hz"],
        "seconds": seconds,
        "fps_target": fps,
        "frame_interval_ms": frames,
        "lag_ms": {
            "median": float(np.median(lag_ms)),
            "p99": float(np.percentile(lag_ms, 99)),
            "max": float(lag_ms.max()),
        },
        "draw_ms": draw_ms,
        "input_events": result.input_events,
        "status": result.status,
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=30.0)
    parser.add_argument("--scenario", default="paper_condition_2")
    parser.add_argument("--fps", type=float, default=30.0)
    args = parser.parse_args()
    print(json.dumps(run(args.seconds, args.scenario, args.fps)))


if __name__ == "__main__":
    main()

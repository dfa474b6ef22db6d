"""The ``cocreate play`` and ``cocreate replay`` subcommands (``view`` is ``replay``'s alias).

``cocreate play SCENARIO [--seat 1] [--input gamepad|keyboard|mouse]
[--duration S] [--out DIR] [--mapping FILE] [--panel]`` lets a person take
a seat (:mod:`cocreate_ma.live.play`); ``--input-log FILE`` replays a recorded
input log without a window instead. ``cocreate replay RUN [--speed X]
[--video FILE]`` shows a recorded run, or writes it as a GIF or MP4
(:mod:`cocreate_ma.live.viewer`). Kept apart from :mod:`cocreate_ma.cli.main` so the
window's code is imported only by these commands.
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path
from typing import Any

COMMANDS = ("play", "replay", "view")
USER_ERROR = 2


def add_parsers(sub: Any) -> None:
    """Add ``play``, ``replay`` and ``view`` to the ``cocreate`` subparsers."""
    play = sub.add_parser("play", help="take a seat yourself: game pad, keyboard or mouse")
    play.add_argument("scenario", help="bundled name, name on COCREATE_SCENARIO_PATH, or path")
    play.add_argument("--seat", type=int, default=1, help="your seat: 0 left, 1 right (default 1)")
    play.add_argument(
        "--input",
        default="keyboard",
        choices=("gamepad", "keyboard", "mouse"),
        help="gamepad: any SDL pad (stick and a button, docs/play.md); keyboard: arrows or"
        " WASD and space; mouse: the hand follows the pointer, left button closes it",
    )
    play.add_argument("--duration", type=float, help="simulated seconds (default: the scenario's)")
    play.add_argument("--seed", type=int, help="session seed (default: the scenario's)")
    play.add_argument("--out", type=Path, help="run directory (default: runs/ID-play-seatN-TIME)")
    play.add_argument("--force", action="store_true", help="replace a trajectory already in --out")
    play.add_argument("--mapping", type=Path, help="TOML file overriding the controls")
    play.add_argument(
        "--panel",
        action="store_true",
        help="show the other player's motiv, ruled, habit and the games so far (off: the"
        " paper's participants saw none of it)",
    )
    play.add_argument("--fps", type=float, default=30.0, help="frames per second of the window")
    play.add_argument(
        "--speed",
        type=float,
        default=1.0,
        help="session seconds per wall second (for tests and demos; people play at 1)",
    )
    play.add_argument(
        "--input-log",
        type=Path,
        help="replay this input_log.jsonl without a window: the identical session",
    )
    for name, text in (
        ("replay", "show a recorded run again, or write it as a video (records only)"),
        ("view", "the same as replay (another name for it)"),
    ):
        replay = sub.add_parser(name, help=text)
        replay.add_argument("run", help="a run directory or its trajectory.parquet")
        replay.add_argument("--speed", type=float, default=1.0, help="simulated s per wall s")
        replay.add_argument(
            "--video", "--out", dest="video", type=Path, help="write this .gif or .mp4 instead"
        )
        replay.add_argument("--fps", type=float, default=10.0, help="frames per second (video)")
        replay.add_argument("--size", default="640x360", help="frame size WIDTHxHEIGHT")
        replay.add_argument("--quiet", action="store_true", help="no progress bar")


def main(args: argparse.Namespace) -> int:
    """Run ``play``, ``replay`` or ``view``; user mistakes print one line and give 2."""
    from cocreate_ma.live.input_map import MappingError
    from cocreate_ma.live.play import PlayError

    try:
        if args.command == "play":
            return _play(args)
        return _replay(args)
    except (PlayError, MappingError, ValueError) as exc:
        print(f"cocreate {args.command}: error: {exc}", file=sys.stderr)
        return USER_ERROR


def _play(args: argparse.Namespace) -> int:
    from cocreate_ma.live import play
    from cocreate_ma.live.input_map import InputMapping, load_mapping
    from cocreate_ma.record.trajectory import has_trajectory
    from cocreate_ma.reports import run_summary

    if args.input_log is not None:
        if not args.input_log.is_file():
            raise play.PlayError(f"--input-log {args.input_log}: no such file")
        result = play.replay_input_log(
            args.input_log, scenario_name=args.scenario, out=args.out, overwrite=args.force
        )
    else:
        if args.duration is not None and not (math.isfinite(args.duration) and args.duration > 0):
            raise play.PlayError(f"--duration must be a positive number, got {args.duration}")
        if args.out is not None and has_trajectory(args.out) and not args.force:
            raise play.PlayError(
                f"--out {args.out} already holds a trajectory: --force replaces it"
            )
        mapping = load_mapping(args.mapping) if args.mapping else InputMapping()
        result = play.play(
            args.scenario,
            play.PlayOptions(
                seat=args.seat,
                input=args.input,
                duration_s=args.duration,
                out=args.out,
                seed=args.seed,
                mapping=mapping,
                panel=args.panel,
                speed=args.speed,
                fps=args.fps,
                overwrite=args.force,
            ),
        )
    print(run_summary.catalogue_table(result.catalogue))
    if result.frame_times_s:
        stats = play.jitter_ms(result.frame_times_s)
        print(
            f"frames: {stats['frames']:.0f}, interval median {stats['median_ms']:.1f} ms, "
            f"p99 {stats['p99_ms']:.1f} ms; session behind the clock at most "
            f"{max(result.lag_s, default=0.0) * 1000:.0f} ms"
        )
    print(f"trajectory: {result.out / 'trajectory.parquet'} ({result.status})")
    print(f"input log: {args.input_log or result.out / play.INPUT_LOG}")
    return 0


def _replay(args: argparse.Namespace) -> int:
    from cocreate_ma.live import viewer
    from cocreate_ma.record.trajectory import Trajectory

    if not (math.isfinite(args.speed) and args.speed > 0):
        raise ValueError(f"--speed must be positive, got {args.speed}")
    try:
        width, height = (int(v) for v in str(args.size).lower().split("x"))
    except ValueError:
        raise ValueError(f"--size must be WIDTHxHEIGHT, e.g. 640x360, got {args.size!r}") from None
    if not Path(args.run).exists():
        raise ValueError(f"{args.run}: no run directory or trajectory file")
    trajectory = Trajectory.load(args.run)
    if args.video is not None:
        count = viewer.write_run_video(
            trajectory,
            args.video,
            fps=args.fps,
            size=(width, height),
            speed=args.speed,
            progress=not args.quiet,
        )
        print(f"video: {args.video} ({count} frames)")
        return 0
    viewer.view(trajectory, speed=args.speed, size=(width, height))
    return 0

"""The ``cocreate`` command.

``cocreate run SCENARIO [--seed N] [--duration S] [--out DIR] [--video]``
runs one session and writes its trajectory; ``cocreate scenarios``,
``cocreate players`` and ``cocreate studies`` list what is available;
``cocreate validate FILE`` checks a scenario or study file; ``cocreate
diagnose`` prints where co-creation stops (:mod:`cocreate_ma.analysis.diagnose`)
in recorded runs, in a study's sessions or in fresh sessions of a scenario. A
user mistake prints one line and exits with 2.

This module parses the arguments and prints; the commands' groups live in
:mod:`~cocreate_ma.cli.study` (studies), :mod:`~cocreate_ma.cli.records`
(``games``, ``diagnose``) and :mod:`~cocreate_ma.cli.play` (``play``,
``replay``, ``view``), and what they compute in the library.
"""

from __future__ import annotations

import argparse
import inspect
import os
import re
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from cocreate_ma import fpenv, scenario
from cocreate_ma.cli import play as play_cli
from cocreate_ma.cli import records as cli_records
from cocreate_ma.cli import study as cli_study
from cocreate_ma.cli.common import USER_ERROR, UserError, check_duration
from cocreate_ma.players import registry as roster
from cocreate_ma.record.trajectory import TrajectoryError
from cocreate_ma.reports import run_summary


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> Any:  # one line, exit 2, no usage dump
        raise UserError(message)


def _parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="cocreate", description="Co-creation of interaction games.")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    run = sub.add_parser("run", help="run one session of a scenario")
    run.add_argument("scenario", help="bundled name, name on COCREATE_SCENARIO_PATH, or path")
    run.add_argument(
        "--seed", type=int, help="session seed, 0 .. 2**63-1 (default: the scenario's)"
    )
    run.add_argument(
        "--duration",
        type=float,
        help="simulated seconds, at most 86400 (default: the scenario's)",
    )
    run.add_argument("--out", type=Path, help="output directory (default: runs/ID-seedN)")
    keep = run.add_mutually_exclusive_group()
    keep.add_argument("--force", action="store_true", help="replace a trajectory already in --out")
    keep.add_argument(
        "--resume",
        action="store_true",
        help="continue the interrupted session in --out (same scenario, seed, duration)",
    )
    run.add_argument(
        "--video",
        nargs="?",
        const="video.gif",
        metavar="FILE",
        help="also write a video drawn from the record (default video.gif in --out; .gif or .mp4;"
        " a bare file name goes into --out)",
    )
    run.add_argument("--video-fps", type=int, default=10, help="frames per second of the video")
    run.add_argument("--quiet", action="store_true", help="no progress bar")
    run.add_argument(
        "--no-decisions",
        action="store_true",
        help="do not write decisions.parquet (every action's values at every decision)",
    )
    sub.add_parser("scenarios", help="list scenarios, one line each")
    sub.add_parser("players", help="list player aliases, one line each")
    sub.add_parser("studies", help="list the bundled studies, one line each")
    validate = sub.add_parser("validate", help="check a scenario or study file")
    validate.add_argument("file", help="a scenario file, or a study file ([study], [cells.*])")
    for cmd in (run, validate):
        cmd.add_argument(
            "--plugin-path",
            action="append",
            default=[],
            metavar="DIR",
            help="also look for 'module:attr' players in DIR (repeatable; "
            "see COCREATE_PLUGIN_PATH)",
        )
    cli_study.add_parsers(sub)  # plot, sweep, study
    cli_records.add_parsers(sub)  # games, diagnose
    play_cli.add_parsers(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point; returns the exit code (141 if the reader of stdout went away).

    Run as the ``cocreate`` command (``argv`` None), it first makes sure that
    the process has the baseline C maths (:func:`cocreate_ma.fpenv.ensure_canonical`),
    so that a session gives the same bytes on every x86-64 CPU.
    """
    if argv is None:
        fpenv.ensure_canonical()
    code = _main(argv)
    try:
        sys.stdout.flush()  # here rather than at exit, where a closed pipe would be reported
    except BrokenPipeError:
        return _broken_pipe()
    return code


def _main(argv: Sequence[str] | None) -> int:
    try:
        args = _parser().parse_args(argv)
        if args.command == "run":
            return _run(args)
        if args.command == "scenarios":
            return _scenarios()
        if args.command == "players":
            return _players()
        if args.command == "studies":
            return _studies()
        if args.command in cli_records.COMMANDS:
            return cli_records.main(args)
        if args.command in cli_study.COMMANDS:
            return cli_study.main(args)
        if args.command in play_cli.COMMANDS:
            return play_cli.main(args)
        return _validate(args)
    except (UserError, scenario.ScenarioError, roster.PlayerError, TrajectoryError) as exc:
        print(f"cocreate: error: {exc}", file=sys.stderr)
        return USER_ERROR
    except BrokenPipeError:  # before OSError, of which it is one
        return _broken_pipe()
    except OSError as exc:  # a missing file, a bad or unwritable --out
        print(f"cocreate: error: {exc}", file=sys.stderr)
        return USER_ERROR
    except KeyboardInterrupt:
        print("cocreate: interrupted (what was recorded so far is kept)", file=sys.stderr)
        return 130


def _broken_pipe() -> int:
    """The reader went away (``cocreate games ... | head``): stop quietly.

    Python would report the pipe again when it flushes stdout at exit, so
    stdout is pointed at /dev/null first.
    """
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
    except (OSError, ValueError):  # stdout without a file descriptor (captured)
        pass
    return 141  # 128 + SIGPIPE, as a shell reports a command killed by the pipe


def _run(args: argparse.Namespace) -> int:
    with roster.plugin_path(args.plugin_path):
        return _run_session(args)


def _run_session(args: argparse.Namespace) -> int:
    from cocreate_ma.record.trajectory import has_trajectory
    from cocreate_ma.session import SessionOptions, run_scenario

    spec = scenario.load(args.scenario)
    seed = spec.seed if args.seed is None else args.seed
    if not 0 <= seed <= scenario.MAX_SEED:
        raise UserError(f"--seed must be >= 0 and <= 2**63-1 (as in scenario files), got {seed}")
    if args.duration is not None:
        check_duration(args.duration)
    if args.video_fps <= 0:
        raise UserError(f"--video-fps must be positive, got {args.video_fps}")
    out = args.out or Path("runs") / f"{spec.id}-seed{seed}"
    if out.exists() and not out.is_dir():
        raise UserError(f"--out {out} exists and is not a directory")
    if has_trajectory(out) and not (args.force or args.resume):
        raise UserError(
            f"--out {out} already holds a trajectory: --force replaces it, --resume continues it"
        )
    if args.resume and not has_trajectory(out):
        raise UserError(f"--resume: no trajectory in {out} to continue")
    _warn_size(args.duration if args.duration is not None else spec.duration_s)
    video = _video_path(args.video, out)
    options = SessionOptions(
        out_dir=out,
        decisions=not args.no_decisions,
        progress=not args.quiet,
        overwrite=args.force,
        resume=args.resume,
    )
    trajectory = run_scenario(spec, seed, options=options, duration_s=args.duration)
    summary, catalogue = run_summary.write_summary(trajectory, out)
    if video is not None:
        from cocreate_ma.live.viewer import write_run_video

        # Drawn from the record after the run, streamed to disk: no frame is kept.
        write_run_video(trajectory, video, fps=args.video_fps, progress=not args.quiet)
    print(
        f"{spec.id} seed {seed}: {summary['steps']} steps, {summary['sim_s']:.1f} s simulated "
        f"in {summary['wall_s']:.1f} s"
    )
    print("events: " + ", ".join(f"{k} {n}" for k, n in summary["events"].items()))
    print(run_summary.catalogue_table(catalogue))
    print(f"trajectory: {out / 'trajectory.parquet'}")
    if video is not None:
        print(f"video: {video}")
    return 0


def _video_path(given: str | None, out: Path) -> Path | None:
    """Where ``--video`` writes: None, a bare name inside ``out``, or the path as given."""
    if given is None:
        return None
    path = Path(given)
    if path.suffix.lower() not in (".gif", ".mp4"):
        raise UserError(f"--video {given}: the file must end in .gif or .mp4")
    return out / path if path.parent == Path() else path


#: Trajectory bytes on disk per simulated second of a session with the agent
#: in one seat (20 MB an hour), for the disk-space check of long runs.
DISK_BYTES_PER_SIM_S = 5_600


def _warn_size(duration_s: float) -> None:
    if duration_s > 3600:
        print(
            f"cocreate: note: {duration_s:g} simulated s: expect about "
            f"{duration_s * DISK_BYTES_PER_SIM_S / 1e6:.0f} MB on disk; with the agent, "
            "memory grows to about 0.5 GB over the first 50 minutes and then stays flat, "
            "and a simulated s took about 1 s of wall time on a busy 2-core machine",
            file=sys.stderr,
        )


def _scenarios() -> int:
    for name, path in scenario.available().items():
        try:
            text = scenario.load(path).description
        except scenario.ScenarioError as exc:
            text = f"(invalid: {exc.reason})"
        print(f"{name}  {text}")
    return 0


def _players() -> int:
    for name, target in roster.available().items():
        try:
            doc = inspect.getdoc(roster.resolve(name)) or ""
            first = _plain(doc.split("\n\n")[0]) if doc else ""
        except roster.PlayerError as exc:
            first = f"(unavailable: {exc})"
        print(f"{name}  {target}  {first}")
    return 0


def _plain(text: str) -> str:
    """A docstring's reStructuredText as plain text, on one line.

    ``:class:`~a.b.C``` becomes ``C`` (as Sphinx shows it), ``:func:`a.f``` ``a.f``,
    ````x```` ``x``; ``**bold**`` and ``*emphasis*`` lose their stars.
    """
    text = re.sub(r":[a-z]+(?::[a-z]+)?:`(~?)([^`]*)`", _role_text, text)
    text = re.sub(r"``([^`]*)``", r"\1", text)
    text = re.sub(r"\*\*([^*]+)\*\*|\*([^*\s][^*]*)\*", lambda m: m.group(1) or m.group(2), text)
    return " ".join(text.split())


def _role_text(match: re.Match[str]) -> str:
    short, target = match.group(1), match.group(2)
    if "<" in target:  # :class:`shown text <target>`
        return target.split("<", 1)[0].strip()
    return target.rsplit(".", 1)[-1] if short else target


def _studies() -> int:
    from cocreate_ma import studies

    for name, path in studies.available().items():
        try:
            study = studies.load(path)
            text = f"{study.description} ({len(study.cells)} cells)"
        except studies.StudyFileError as exc:
            text = f"(invalid: {exc.reason})"
        print(f"{name}  {text}")
    return 0


def _validate(args: argparse.Namespace) -> int:
    """Every problem of the file, one line each; players built only if they are classes."""
    from cocreate_ma.studies.files import is_study_file

    if is_study_file(args.file):
        return cli_study.validate(args.file, args.plugin_path)
    with roster.plugin_path(args.plugin_path):
        try:
            spec = scenario.load(args.file)
            unbuilt = [seat.key for seat in spec.seats if not seat.check()]
        except scenario.ScenarioError as exc:
            for error in exc.errors:
                print(f"cocreate: error: {error.line}", file=sys.stderr)
            return USER_ERROR
    print(f"ok: {spec.id}: {spec.description}")
    for key in unbuilt:  # a factory is code: validating a file never calls one
        print(f"note: {key}: a factory, not called; its parameter values are checked on run")
    return 0


if __name__ == "__main__":
    sys.exit(main())

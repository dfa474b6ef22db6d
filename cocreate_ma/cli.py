"""The ``cocreate`` command.

``cocreate run SCENARIO [--seed N] [--duration S] [--out DIR] [--video]``
runs one session and writes its trajectory; ``cocreate scenarios`` and
``cocreate players`` list what is available; ``cocreate validate FILE``
checks a scenario file; ``cocreate diagnose`` prints where co-creation
stops (:mod:`cocreate_ma.diagnose`) in recorded runs or in fresh sessions
of a scenario. A user mistake prints one line and exits with 2.
"""

from __future__ import annotations

import argparse
import inspect
import json
import math
import os
import re
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from cocreate_ma import cli_study, games, play_cli, roster, run_summary, scenario
from cocreate_ma.trajectory import TrajectoryError, strict_value

USER_ERROR = 2

#: What the columns of ``cocreate games`` mean (its --help; a short form is printed).
GAMES_LEGEND = """\
Columns: game = the detector's name; initiator = the seat that began the first
cycle; start_s, end_s = simulated seconds from the first cycle's start to the
last one's end; cycles = cycles in a row; reciprocated = yes when the cycle
repeated (2 or more in a row).

Candidate new games are motifs that recur and no detector names. A line
'x7 (chance 0.1): A:in A:out cross>B' reads: the motif occurred 7 times, where
0.1 was expected by chance (seat 1's events shifted in time); its tokens, with
A the seat that acts first in it and B the other: A:out / A:in = A's arm goes
out / in; A:grasp / A:release = A takes / lets go of the ball; cross>B = the
ball passes the middle toward B; land = the ball lands; roll = it starts to
roll. See cocreate_ma/games/motifs.py."""
_GAMES_KEY = (
    "key: initiator = the seat that began; start_s, end_s in simulated s; cycles in a row; "
    "reciprocated = 2 or more"
)
_MOTIFS_KEY = (
    "key: xN = occurrences, chance = expected by chance; A = the seat acting first, B = the "
    "other; A:out/A:in arm out/in, A:grasp/A:release, cross>B ball toward B, land, roll "
    "(cocreate games --help)"
)


class UserError(Exception):
    """A mistake of the user's: reported in one line, exit code 2."""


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
    validate = sub.add_parser("validate", help="check a scenario file")
    validate.add_argument("file")
    for cmd in (run, validate):
        cmd.add_argument(
            "--plugin-path",
            action="append",
            default=[],
            metavar="DIR",
            help="also look for 'module:attr' players in DIR (repeatable; "
            "see COCREATE_PLUGIN_PATH)",
        )
    explore = sub.add_parser("exploration", help="the agent's exploration over time")
    explore.add_argument("--seeds", type=int, default=4)
    explore.add_argument("--duration", type=float, default=180.0)
    explore.add_argument(
        "--agent",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="a keyword of the co-creation agent (value as JSON, e.g. pool_info=true),"
        " for every agent condition; repeatable",
    )
    cli_study.add_parsers(sub)  # plot, sweep, study, emergence, cocreation
    games_cmd = sub.add_parser(
        "games",
        help="the games that emerged in a trajectory",
        description="The games that emerged in a trajectory, as a table.\n\n" + GAMES_LEGEND,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    games_cmd.add_argument(
        "trajectory", nargs="?", help="a run directory or its trajectory.parquet"
    )
    games_cmd.add_argument("--json", action="store_true", help="print JSON instead of a table")
    games_cmd.add_argument(
        "--detector",
        action="append",
        default=[],
        metavar="MODULE:ATTR",
        help="also run this detector function (e.g. mygames:detect; the working directory"
        " is searched, as for players); repeatable",
    )
    games_cmd.add_argument(
        "--list", action="store_true", help="list the detectors (no trajectory needed)"
    )
    games_cmd.add_argument(
        "--plugin-path",
        action="append",
        default=[],
        metavar="DIR",
        help="also look for --detector modules in DIR (repeatable; see COCREATE_PLUGIN_PATH)",
    )
    diag = sub.add_parser("diagnose", help="where co-creation stops: the phase funnel")
    diag.add_argument(
        "targets", nargs="+", help="run directories or trajectory files; with --seeds, a scenario"
    )
    diag.add_argument("--seeds", type=int, help="run this many sessions of the scenario")
    diag.add_argument("--first-seed", type=int, default=0)
    diag.add_argument(
        "--duration", type=float, help="simulated s per session (default: scenario's)"
    )
    diag.add_argument("--workers", type=int, help="local processes (default: CPU count)")
    diag.add_argument("--scheduler", help="Dask scheduler address, to run on a cluster")
    for seat in (0, 1):
        diag.add_argument(f"--seat{seat}", metavar="ALIAS", help=f"another player for seat {seat}")
        diag.add_argument(
            f"--seat{seat}-param",
            action="append",
            default=[],
            metavar="KEY=VALUE",
            help=f"a keyword of --seat{seat}'s player (value as JSON); repeatable",
        )
    diag.add_argument("--json", action="store_true", help="print JSON instead of a table")
    play_cli.add_parsers(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point; returns the exit code (141 if the reader of stdout went away)."""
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
        if args.command == "games":
            return _games(args)
        if args.command in cli_study.COMMANDS:
            return cli_study.main(args)
        if args.command == "exploration":
            return _exploration(args)
        if args.command == "diagnose":
            return _diagnose(args)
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
    from cocreate_ma import __version__
    from cocreate_ma.session import run_session
    from cocreate_ma.trajectory import has_trajectory

    spec = scenario.load(args.scenario)
    seed = spec.seed if args.seed is None else args.seed
    if not 0 <= seed <= scenario.MAX_SEED:
        raise UserError(f"--seed must be >= 0 and <= 2**63-1 (as in scenario files), got {seed}")
    if args.duration is not None:
        _check_duration(args.duration)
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
    env = spec.make_env(duration_s=args.duration)
    players = spec.make_players()

    from cocreate_ma.decisions import DecisionRecorder

    recorder = None if args.no_decisions else DecisionRecorder(players, out)
    meta: dict[str, Any] = {
        "scenario": spec.as_dict(),
        "duration_s": env.max_cycles / env.world.config.control_hz,  # as run, after --duration
    }
    try:
        trajectory = run_session(
            env,
            players,
            seed,
            out_dir=out,
            meta=meta,
            progress=not args.quiet,
            on_step=recorder,
            overwrite=args.force,
            resume=args.resume,
        )
    finally:
        env.close()
        if recorder is not None:
            recorder.close()  # what was decided is kept even if the session failed
    catalogue = games.detect(trajectory)
    summary = run_summary.summarize(trajectory)
    summary["cocreate_ma"] = __version__
    summary["games"] = catalogue.as_dict()
    text = json.dumps(strict_value(summary), indent=2, allow_nan=False)
    (out / "summary.json").write_text(text + "\n")
    if video is not None:
        from cocreate_ma.viewer import write_run_video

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


def _agent_params(pairs: Sequence[str]) -> dict[str, Any]:
    """``--agent KEY=VALUE`` pairs as keyword arguments, checked on a real agent."""
    from cocreate_ma.agent import CoCreationAgent

    params = _pairs("--agent", pairs)
    if "preset" in params:
        raise UserError("--agent preset=...: the conditions set the preset")
    try:
        CoCreationAgent(**params)
    except (TypeError, ValueError) as exc:
        raise UserError(f"--agent {' '.join(pairs)}: {exc}") from exc
    return params


def _check_duration(duration: float) -> None:
    # 20 Hz is the default control rate; the env repeats the check with the scenario's.
    if not (math.isfinite(duration) and 0.05 <= duration <= scenario.MAX_DURATION_S):
        raise UserError(
            f"--duration must be a finite number of seconds in [0.05, "
            f"{scenario.MAX_DURATION_S:g}] (24 h, as in scenario files), got {duration}"
        )


#: Trajectory bytes on disk per simulated second, measured on a 60-minute
#: session with the agent in one seat (docs/experiments.md): 20 MB an hour.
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


def _exploration(args: argparse.Namespace) -> int:
    from cocreate_ma import study

    if args.seeds <= 0:
        raise UserError(f"--seeds must be positive, got {args.seeds}")
    _check_duration(args.duration)
    rows = study.exploration(
        range(args.seeds), args.duration, agent_params=_agent_params(args.agent)
    )
    for row in rows:
        distinct = ", ".join(
            f"{k[9:]} {v[1]:.0f} ({v[0]}-{v[2]})"
            for k, v in row.items()
            if k.startswith("distinct")
        )
        entropy = " ".join(f"{e:.2f}" for e in row["entropy_bits_per_window"])
        print(
            f"{row['preset']:<5} vs {row['partner']:<18} n={row['n']}  distinct actions: "
            f"{distinct}  entropy per 30 decisions (bits): {entropy}"
        )
    return 0


def _pairs(option: str, pairs: Sequence[str]) -> dict[str, Any]:
    """``KEY=VALUE`` pairs as keyword arguments (values parsed as JSON where they parse)."""
    params: dict[str, Any] = {}
    for pair in pairs:
        key, sep, text = pair.partition("=")
        if not sep or not key:
            raise UserError(f"{option} {pair!r}: expected KEY=VALUE")
        try:
            params[key] = json.loads(text)
        except json.JSONDecodeError:
            params[key] = text
    return params


def _diagnose(args: argparse.Namespace) -> int:
    from cocreate_ma import diagnose
    from cocreate_ma.funnel_table import format_funnel
    from cocreate_ma.trajectory import Trajectory

    seats: list[Any] = []
    for seat in (0, 1):
        alias, params = (
            getattr(args, f"seat{seat}"),
            _pairs(f"--seat{seat}-param", getattr(args, f"seat{seat}_param")),
        )
        if params and alias is None:
            raise UserError(f"--seat{seat}-param needs --seat{seat}")
        if alias is not None:
            roster.build(alias, params)  # a bad name or keyword fails here, in one line
        seats.append(None if alias is None else (alias, params))
    if args.seeds is None:
        if any(s is not None for s in seats) or args.duration is not None:
            raise UserError("--seat0, --seat1 and --duration need --seeds (to run sessions)")
        funnels = []
        for target in args.targets:
            if not Path(target).exists():
                raise UserError(
                    f"{target}: no run directory or trajectory file "
                    "(to run sessions of a scenario, give --seeds)"
                )
            funnels.append(diagnose.diagnose(Trajectory.load(target)))
        title = f"{len(funnels)} trajectories" if len(funnels) > 1 else args.targets[0]
        sources: list[Any] = list(args.targets)
    else:
        funnels, title, sources = _diagnose_sessions(args, tuple(seats))
    agg = diagnose.aggregate(funnels)
    if args.json:
        print(json.dumps({"aggregate": agg, "sources": sources, "sessions": funnels}, indent=1))
    else:
        print(title)
        print(format_funnel(agg))
    return 0


def _diagnose_sessions(args: argparse.Namespace, seats: Any) -> tuple[list[Any], str, list[str]]:
    from cocreate_ma.sweep import Job, run_jobs

    if len(args.targets) != 1:
        raise UserError("--seeds runs one scenario: give exactly one")
    if args.seeds <= 0:
        raise UserError(f"--seeds must be positive, got {args.seeds}")
    if args.first_seed < 0 or args.first_seed + args.seeds > scenario.MAX_SEED:
        raise UserError(
            f"--first-seed: seeds must lie in [0, {scenario.MAX_SEED}] (as in scenario files),"
            f" got {args.first_seed}"
        )
    if args.workers is not None and args.workers < 1:
        raise UserError(f"--workers must be >= 1, got {args.workers}")
    if args.duration is not None:
        _check_duration(args.duration)
    spec = scenario.load(args.targets[0])
    seeds = range(args.first_seed, args.first_seed + args.seeds)
    jobs = [
        Job(args.targets[0], s, label=spec.id, duration_s=args.duration, seats=seats) for s in seeds
    ]

    from cocreate_ma.progress import Progress

    progress = Progress([1.0] * len(jobs))
    results = run_jobs(
        jobs,
        workers=args.workers,
        scheduler=args.scheduler,
        on_result=lambda i, _: progress.update(i),
    )
    progress.close()
    names = " vs ".join(results[0]["seats"]) if results else ""
    title = f"{spec.id} ({names}), seeds {seeds.start}-{seeds.stop - 1}"
    if args.duration is not None:
        title += f", {args.duration:g} s sessions"
    return [r["diagnose"] for r in results], title, [f"seed {r['seed']}" for r in results]


def _games(args: argparse.Namespace) -> int:
    from cocreate_ma.trajectory import Trajectory

    with roster.plugin_path(args.plugin_path):
        for target in args.detector:
            try:
                name, detector = games.load(target)
            except games.DetectorError as exc:
                raise UserError(str(exc)) from exc
            games.register(name, detector)
    if args.list:
        for name, origin, doc in games.available():
            print(f"{name}  {origin}  {doc}")
        return 0
    if args.trajectory is None:
        raise UserError("give a trajectory (a run directory or its trajectory.parquet), or --list")
    trajectory = Trajectory.load(args.trajectory)
    catalogue = games.detect(trajectory)  # skipped plugins: a line of the table, a JSON key
    if args.json:
        print(json.dumps(catalogue.as_dict(), indent=2))
    else:
        print(run_summary.catalogue_table(catalogue))
        if catalogue.detections:
            print(_GAMES_KEY)
        if any(c.matches is None for c in catalogue.candidates):
            print(_MOTIFS_KEY)
    return 0


def _validate(args: argparse.Namespace) -> int:
    """Every problem of the file, one line each; players built only if they are classes."""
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

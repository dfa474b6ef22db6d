"""The ``cocreate`` subcommands for figures and studies: plot, sweep, study, emergence, cocreation.

Every study runs on :func:`cocreate_ma.studies.runner.run_study` (through
:func:`execute`); scenarios, seats and the detectors are loaded before any
session, so a broken plugin fails at once, in one line.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import shlex
import time
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from cocreate_ma.cli.common import (
    UserError,
    add_detector_options,
    agent_params,
    check_duration,
    check_seeds,
    parse_pairs,
    register_detectors,
)
from cocreate_ma.record.trajectory import strict_value
from cocreate_ma.studies.sweep import Job

COMMANDS = ("plot", "sweep", "study", "emergence", "cocreation")

#: The emergence table's columns (``cocreate emergence --help`` and the README).
EMERGENCE_LEGEND = """\
columns: n = sessions in the cell; reciprocated = sessions in which the scenario's
own game was reciprocated (its cycle repeated at least twice in a row); fraction and
95% CI = reciprocated / n with its Wilson interval; mean max cycles = the longest run
of that game per session, in cycles (1 = done once, not reciprocated), averaged over
the cell; other games = sessions that reciprocated some other game; distinct actions
= how many of the 125 grid actions seat 0 chose at least once (mean; '-' for players
that report none); 2nd cycle ruled up / error down = of the reciprocated sessions with
agent values, in how many the second cycle's ruled (prediction error) summed over the
rule types was higher (lower) than the first's."""

#: The sweep and co-creation tables' columns.
SWEEP_LEGEND = """\
columns: n = sessions; any game = sessions with some game reciprocated (cycle repeated
at least twice in a row), 95% Wilson interval; shifted (p) = the same on each session's
time-shift surrogate (chance: each seat's record kept, coupling in time destroyed) and
the exact one-sided McNemar p against it; one column per game = sessions that
reciprocated it (its shifted count in brackets); ball out of play = mean and max share
of the session the ball was out of everyone's play; 2nd cycle more ruled = of the
sessions with a reciprocated game and agent values, in how many cycle 2 was more ruled."""

_RUN_HELP = """\
Results: with --out DIR each finished session is appended to DIR/results.jsonl at
once; an interrupted study (Ctrl-C, SIGTERM) keeps them, and --resume runs only
what is missing, with results identical to an uninterrupted run; a study resumed
with more seeds grows. A failing session is recorded with its error and the others
go on; the progress line's ETA weighs sessions by their simulated duration."""


def add_parsers(sub: Any) -> None:
    """Add this module's subcommands to the ``cocreate`` subparsers."""
    raw = argparse.RawDescriptionHelpFormatter
    plot = sub.add_parser(
        "plot",
        help="figures of a recorded run (PNG and SVG)",
        description="Figures of a recorded run, from its files alone: the interaction "
        "timeline (paper Fig. 13), ruled and prediction error with each game's cycles "
        "(Fig. 14), motiv, habit and trust per rule type, and with --at all 125 actions "
        "in ruled-habit space at those times (Fig. 15-17; needs decisions.parquet). Given a "
        "study directory (with results.jsonl): emergence rates per label with intervals and "
        "the time-shift baseline, and action entropy over time.",
    )
    plot.add_argument("run", help="a run directory (cocreate run --out) or a study's (--out)")
    plot.add_argument("--at", type=float, nargs="+", default=[], metavar="T_S",
                      help="times (s) for the action-space figure, e.g. --at 21 31 40")  # fmt: skip
    plot.add_argument("--out", type=Path, help="where to write (default: RUN/figures)")
    add_detector_options(plot)

    sweep = sub.add_parser(
        "sweep",
        help="any scenarios over seeds, the games tabulated",
        description="Run each scenario over seeds (robot_robot, your own file, ...) and "
        "tabulate the games.\n\n" + SWEEP_LEGEND + "\n\n" + _RUN_HELP,
        formatter_class=raw,
    )
    sweep.add_argument("scenarios", nargs="+", metavar="SCENARIO", help="names or files")
    sweep.add_argument("--seeds", type=int, default=10, help="seeds per scenario")
    sweep.add_argument("--duration", type=float, help="simulated s (default: the scenario's)")
    sweep.add_argument(
        "--seat", action="append", default=[], metavar="SEAT=PLAYER[:KEY=VALUE,...]",
        help="another player for a seat, e.g. 0=random, 1=naive_participant:hold_s=2,"
        "responsiveness=0.5 or 0=mymodule:MyPlayer; repeatable",
    )  # fmt: skip
    sweep.add_argument(
        "--keep-runs", action="store_true",
        help="also write each session's trajectory and decisions.parquet to DIR/sessions/"
        " (about 1.8 MB per 3-minute session of one agent; cocreate plot reads them)",
    )  # fmt: skip
    _study_options(sweep, agent=True)

    study = sub.add_parser(
        "study",
        help="the paper's study: four conditions, report.md and report.html",
        description="cocreate study paper: the paper's four conditions (1: expert partner, "
        "fast, 1 min; 2: N participants, fast, 3 min; 3: N other participants, slow, 3 min; "
        "4: one participant, fast, 14 min) and a random-player baseline on condition 2's "
        "participants; writes DIR/report.md, DIR/report.html, DIR/figures/ and one "
        "representative session per condition under DIR/sessions/.\n\n"
        "Table cells: k/n [95% Wilson interval] shift s · paper k/n = sessions that "
        "reciprocated the game (cycle repeated at least twice in a row), the same on the "
        "time-shift surrogate (chance), and the paper's count. mean max cycles = longest "
        "run of any game per session, averaged; distinct actions = grid actions the agent "
        "chose at least once; entropy = of its chosen actions (bits); ball out = share of "
        "the session the ball was out of play.\n\n" + _RUN_HELP,
        formatter_class=raw,
    )
    study.add_argument("name", choices=["paper"], help="the study to run")
    study.add_argument("--participants", type=int, default=60, help="N, per condition 2 and 3")
    study.add_argument("--single", type=int, default=1,
                       help="sessions of conditions 1 and 4 (the paper: 1)")  # fmt: skip
    study.add_argument("--no-baseline", action="store_true", help="leave out the random player")
    study.add_argument(
        "--duration", type=float,
        help="simulated s of every session, replacing the conditions' 1, 3 and 14 min"
        " (a quick look; the report says so)",
    )  # fmt: skip
    _study_options(study, agent=True, out_required=True)

    emergence = sub.add_parser(
        "emergence",
        help="how often each game emerges, against baselines",
        description="Each game's scenario with seat 0 filled by each condition.\n\n"
        + EMERGENCE_LEGEND + "\n\n" + _RUN_HELP,
        formatter_class=raw,
    )  # fmt: skip
    emergence.add_argument("--seeds", type=int, default=20, help="seeds per cell")
    emergence.add_argument("--duration", type=float, default=180.0, help="simulated s")
    emergence.add_argument("--games", nargs="+", help="games to study (default: all five)")
    emergence.add_argument("--conditions", nargs="+", help="seat-0 conditions (default: all)")
    _study_options(emergence, agent=True)

    cocreation = sub.add_parser(
        "cocreation",
        help="any game co-created: paper conditions, two agents, baselines",
        description="Cells of the paper's model and its baselines.\n\n"
        + SWEEP_LEGEND + "\n\n" + _RUN_HELP,
        formatter_class=raw,
    )  # fmt: skip
    cocreation.add_argument("--seeds", type=int, default=20, help="seeds per cell")
    cocreation.add_argument("--duration", type=float, default=180.0, help="simulated s")
    cocreation.add_argument("--cells", nargs="+", help="cells (default: all but the extensions)")
    _study_options(cocreation)


def _study_options(cmd: Any, agent: bool = False, out_required: bool = False) -> None:
    cmd.add_argument("--first-seed", type=int, default=0)
    cmd.add_argument("--workers", type=int, help="local processes (default: CPU count)")
    cmd.add_argument("--scheduler", help="Dask scheduler address, to run on a cluster")
    cmd.add_argument("--out", type=Path, required=out_required, metavar="DIR",
                     help="study directory: results.jsonl, the table, figures")  # fmt: skip
    cmd.add_argument("--resume", action="store_true", help="continue the study in --out DIR")
    cmd.add_argument("--quiet", action="store_true", help="no progress line")
    if agent:
        cmd.add_argument(
            "--agent", action="append", default=[], metavar="KEY=VALUE",
            help="a keyword of every co-creation agent (value as JSON); repeatable",
        )  # fmt: skip


def main(args: argparse.Namespace) -> int:
    """Run one of :data:`COMMANDS`; returns the exit code."""
    if args.command == "plot":
        return _plot(args)
    _check_common(args)
    if args.command == "sweep":
        return _sweep(args)
    if args.command == "study":
        return _paper(args)
    if args.command == "emergence":
        return _emergence(args)
    return _cocreation(args)


# ---------------------------------------------------------------- running


def execute(
    jobs: Sequence[Job], args: argparse.Namespace, kind: str, options: Mapping[str, Any]
) -> tuple[list[dict[str, Any]], list[dict[str, Any]]]:
    """Run ``jobs`` with the command's options (:func:`~cocreate_ma.studies.runner.run_study`)."""
    from cocreate_ma.studies.runner import StudyError, run_study

    try:
        return run_study(
            jobs,
            kind,
            options,
            out=args.out,
            resume=args.resume,
            workers=args.workers,
            scheduler=args.scheduler,
            quiet=args.quiet,
        )
    except StudyError as exc:
        raise UserError(str(exc)) from exc


def _check_common(args: argparse.Namespace) -> None:
    for name in ("seeds", "participants", "single"):
        value = getattr(args, name, None)
        if value is not None and value <= 0:
            raise UserError(f"--{name} must be positive, got {value}")
    count = getattr(args, "seeds", None) or getattr(args, "participants", 1) or 1
    check_seeds(args.first_seed, count, args.workers)
    if getattr(args, "duration", None) is not None:
        check_duration(args.duration)
    if args.out is not None:
        from cocreate_ma.studies.results import StudyDirError, check_writable

        try:
            check_writable(args.out)
        except StudyDirError as exc:
            raise UserError(str(exc)) from exc


def _write_table(out: Path | None, name: str, rows: Any, text: str) -> None:
    if out is None:
        return
    # Strict JSON, as the sidecars: a p-value of an empty cell is "nan", not NaN.
    (out / f"{name}.json").write_text(
        json.dumps(strict_value(rows), indent=1, allow_nan=False) + "\n"
    )
    (out / f"{name}.md").write_text(text + "\n")


def _with_agent(override: Any, extra: Mapping[str, Any]) -> Any:
    """``override`` with ``extra`` agent keywords, if its player is a co-creation agent."""
    if not extra or override is None or override[0] not in AGENT_ALIASES:
        return override
    return (override[0], {**override[1], **extra})


AGENT_ALIASES = ("cocreation_agent", "no_habituation_agent")


def _seat(seat: Any, override: Any, extra: Mapping[str, Any]) -> Any:
    """A sweep's seat: the override, or the scenario's agent with ``extra``, or None."""
    if override is None and extra and seat.player in AGENT_ALIASES:
        override = (seat.player, dict(seat.params))
    return _with_agent(override, extra)


# ---------------------------------------------------------------- commands


def _plot(args: argparse.Namespace) -> int:
    from cocreate_ma.reports.plots import plot_run, plot_study

    register_detectors(args)
    if not Path(args.run).exists():
        raise UserError(f"{args.run}: no run directory")
    if (Path(args.run) / "results.jsonl").exists():  # a study directory
        if args.at:
            raise UserError("--at needs a run directory, not a study's")
        for path in plot_study(args.run, args.out):
            print(path)
        return 0
    try:
        paths = plot_run(args.run, args.out, at_s=args.at)
    except ValueError as exc:  # a time before the first decision
        raise UserError(str(exc)) from exc
    for path in paths:
        print(path)
    return 0


def _parse_seat(text: str) -> tuple[int, str, dict[str, Any]]:
    seat, sep, rest = text.partition("=")
    if not sep or seat not in ("0", "1") or not rest:
        raise UserError(f"--seat {text!r}: expected SEAT=PLAYER[:KEY=VALUE,...], SEAT 0 or 1")
    # A player may itself be MODULE:ATTR: only a last part with "=" in it is keywords.
    player, _, params = rest.rpartition(":")
    if "=" not in params:
        player, params = rest, ""
    pairs = [p for p in params.split(",") if p]
    return int(seat), player, parse_pairs(f"--seat {seat}=", pairs)


def _sweep(args: argparse.Namespace) -> int:
    from cocreate_ma import scenario
    from cocreate_ma.players import registry as roster
    from cocreate_ma.studies import cocreation

    extra = agent_params(args.agent)
    overrides: list[Any] = [None, None]
    for text in args.seat:
        seat, player, params = _parse_seat(text)
        roster.build(player, params)  # a bad name or keyword fails here, in one line
        overrides[seat] = (player, params)
    jobs = []
    seen = set()
    for name in args.scenarios:
        spec = scenario.load(name)
        if spec.id in seen:
            raise UserError(f"scenario {spec.id!r} given twice")
        seen.add(spec.id)
        seats = (
            _seat(spec.seats[0], overrides[0], extra),
            _seat(spec.seats[1], overrides[1], extra),
        )
        for seed in range(args.first_seed, args.first_seed + args.seeds):
            out_dir = None
            if args.keep_runs and args.out is not None:
                out_dir = str(args.out / "sessions" / f"{spec.id}-seed{seed}")
            jobs.append(Job(name, seed, label=spec.id, duration_s=args.duration,
                            seats=seats, out_dir=out_dir, decisions=True))  # fmt: skip
    options = {k: v for k, v in vars(args).items() if k not in ("out", "resume", "quiet")}
    results, _ = execute(jobs, args, "sweep", _plain(options))
    rows = cocreation.tabulate(results) if results else []
    text = (
        cocreation.markdown(rows) + "\n\n" + SWEEP_LEGEND + "\n\n" + _diagnose_hint(args, overrides)
    )
    print(text)
    _write_table(args.out, "table", rows, text)
    return 0


def _diagnose_hint(args: argparse.Namespace, overrides: Sequence[Any]) -> str:
    """The ``cocreate diagnose`` commands that show where these sessions stop."""
    flags = f" --seeds {args.seeds} --first-seed {args.first_seed}"
    if args.duration is not None:
        flags += f" --duration {args.duration:g}"
    for seat, override in enumerate(overrides):
        if override is not None:
            player, params = override
            flags += f" --seat{seat} {player}"
            flags += "".join(f" --seat{seat}-param {k}={json.dumps(v)}" for k, v in params.items())
    lines = [f"  cocreate diagnose {name}{flags}" for name in args.scenarios]
    return "Where these sessions stop (the phase funnel):\n" + "\n".join(lines)


def _emergence(args: argparse.Namespace) -> int:
    from cocreate_ma.studies import study

    games = args.games or list(study.GAME_SCENARIOS)
    bad = [g for g in games if g not in study.GAME_SCENARIOS]
    if bad:
        raise UserError(f"unknown game(s) {bad}; known: {', '.join(study.GAME_SCENARIOS)}")
    names = args.conditions or list(study.CONDITIONS)
    bad = [c for c in names if c not in study.CONDITIONS]
    if bad:
        raise UserError(f"unknown condition(s) {bad}; known: {', '.join(study.CONDITIONS)}")
    extra = agent_params(args.agent)
    conditions = {c: _with_agent(study.CONDITIONS[c], extra) for c in names}
    seeds = range(args.first_seed, args.first_seed + args.seeds)
    jobs = study.jobs(list(seeds), args.duration, games, conditions)
    options = {k: v for k, v in vars(args).items() if k not in ("out", "resume", "quiet")}
    results, _ = execute(jobs, args, "emergence", _plain(options))
    rows = study.tabulate(results)
    agents = f"; agent keywords {extra}" if extra else ""
    text = (
        study.markdown(rows)
        + f"\n\nseeds {seeds.start}-{seeds.stop - 1}, {args.duration:g} s sessions{agents}\n"
        + EMERGENCE_LEGEND
    )
    print(text)
    _write_table(args.out, "table", rows, text)
    return 0


def _cocreation(args: argparse.Namespace) -> int:
    from cocreate_ma.studies import cocreation

    cells = list(dict.fromkeys(args.cells or cocreation.DEFAULT_CELLS))
    bad = [c for c in cells if c not in cocreation.CELLS]
    if bad:
        raise UserError(f"unknown cell(s) {bad}; known: {', '.join(cocreation.CELLS)}")
    seeds = range(args.first_seed, args.first_seed + args.seeds)
    jobs = cocreation.jobs(list(seeds), args.duration, cells)
    options = {k: v for k, v in vars(args).items() if k not in ("out", "resume", "quiet")}
    results, _ = execute(jobs, args, "cocreation", _plain(options))
    rows = cocreation.tabulate(results)
    text = (
        cocreation.markdown(rows)
        + f"\n\nseeds {seeds.start}-{seeds.stop - 1}, {args.duration:g} s sessions\n"
        + SWEEP_LEGEND
    )
    print(text)
    _write_table(args.out, "table", rows, text)
    return 0


def _plain(options: Mapping[str, Any]) -> dict[str, Any]:
    plain: dict[str, Any] = json.loads(json.dumps(dict(options), default=str))
    return plain


# ---------------------------------------------------------------- the paper


def _paper(args: argparse.Namespace) -> int:
    from cocreate_ma.reports import paper_report
    from cocreate_ma.studies import paper_study

    start = time.monotonic()
    extra = agent_params(args.agent)
    jobs = paper_study.jobs(
        args.participants, args.first_seed, args.single, not args.no_baseline, extra,
        args.duration,
    )  # fmt: skip
    options = {
        "duration_s": args.duration,
        "participants": args.participants,
        "first_seed": args.first_seed,
        "single": args.single,
        "baseline": not args.no_baseline,
        "agent": extra,
    }
    # The single sessions of conditions 1 and 4 are their own representatives:
    # record them now instead of running a 14-minute session twice.
    jobs = [
        dataclasses.replace(
            j, out_dir=str(args.out / paper_study.session_dir(j.label, j.seed)), decisions=True
        )
        if j.label in ("1 expert", "4 long") and args.single == 1
        else j
        for j in jobs
    ]
    results, failed = execute(jobs, args, "study paper", options)
    workers = (
        f"Dask scheduler {args.scheduler}"
        if args.scheduler
        else f"{args.workers or __import__('os').cpu_count()} local workers"
    )
    report = paper_report.write_report(
        args.out,
        results,
        failed,
        jobs,
        {**options, "workers_text": workers, "command": _command(args)},
        workers=args.workers,
        scheduler=args.scheduler,
    )
    print(f"report: {report} ({report.with_suffix('.html').name} beside it); "
          f"{time.monotonic() - start:.0f} s wall, {workers}")  # fmt: skip
    return 0


def _command(args: argparse.Namespace) -> str:
    """The ``cocreate study`` command line that reproduces this study (with --resume)."""
    words = ["cocreate", "study", "paper", "--participants", str(args.participants)]
    words += ["--first-seed", str(args.first_seed), "--single", str(args.single)]
    words += ["--no-baseline"] if args.no_baseline else []
    words += ["--duration", f"{args.duration:g}"] if args.duration is not None else []
    for pair in args.agent:
        words += ["--agent", pair]
    words += ["--out", str(args.out)]
    return " ".join(shlex.quote(w) for w in words)

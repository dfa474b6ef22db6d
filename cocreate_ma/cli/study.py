"""The ``cocreate`` subcommands for figures and studies: plot, sweep, study.

``study`` runs a study file (bundled by name, or a user's path); ``sweep``
runs scenarios over seeds as a study of one cell per scenario. Both run on
the one runner (:func:`cocreate_ma.studies.run`) and write the one report
(:mod:`cocreate_ma.reports.study_report`); scenarios, seats and detectors
are loaded before any session, so a broken plugin fails at once, in one line.
"""

from __future__ import annotations

import argparse
import json
import os
import shlex
import sys
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from cocreate_ma.cli.common import (
    USER_ERROR,
    UserError,
    add_detector_options,
    agent_params,
    check_duration,
    check_seeds,
    parse_pairs,
    register_detectors,
)
from cocreate_ma.studies import RunOptions, Study

COMMANDS = ("plot", "sweep", "study")

_RUN_HELP = """\
Results: with --out DIR each finished session is appended to DIR/results.jsonl at
once, and DIR gets table.md, table.json, analysis.json, report.md, report.html and
figures/; an interrupted study (Ctrl-C, SIGTERM) keeps its sessions, and --resume
runs only what is missing, with results identical to an uninterrupted run; a study
whose cells share their seeds grows when resumed with more of them. A failing
session is recorded with its error and the others go on; the progress line's ETA
weighs sessions by their simulated duration."""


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
        "study directory (with results.jsonl): emergence rates per cell with intervals and "
        "the time-shift baseline, and action entropy over time.",
    )
    plot.add_argument("run", help="a run directory (cocreate run --out) or a study's (--out)")
    plot.add_argument(
        "--at",
        type=float,
        nargs="+",
        default=[],
        metavar="T_S",
        help="times (s) for the action-space figure, e.g. --at 21 31 40",
    )
    plot.add_argument("--out", type=Path, help="where to write (default: RUN/figures)")
    add_detector_options(plot)

    sweep = sub.add_parser(
        "sweep",
        help="any scenarios over seeds, the games tabulated",
        description="Run each scenario over seeds (robot_robot, your own file, ...) and "
        "tabulate the games: a study of one cell per scenario.\n\n" + _RUN_HELP,
        formatter_class=raw,
    )
    sweep.add_argument("scenarios", nargs="+", metavar="SCENARIO", help="names or files")
    sweep.add_argument("--seeds", type=int, default=10, help="seeds per scenario")
    sweep.add_argument("--duration", type=float, help="simulated s (default: the scenario's)")
    sweep.add_argument(
        "--seat",
        action="append",
        default=[],
        metavar="SEAT=PLAYER[:KEY=VALUE,...]",
        help="another player for a seat, e.g. 0=random, 1=naive_participant:hold_s=2,"
        "responsiveness=0.5 or 0=mymodule:MyPlayer; repeatable",
    )
    _study_options(sweep)

    study = sub.add_parser(
        "study",
        help="a study file: its cells over seeds, its table, tests and report",
        description="Run a study: a bundled one by name (cocreate studies lists them: paper, "
        "cocreation, emergence, exploration) or your own file (cocreate validate checks it). "
        "Each cell is a scenario with players in its seats; the table's columns are the "
        "study's measures, explained below the table.\n\n" + _RUN_HELP,
        formatter_class=raw,
    )
    study.add_argument("name", metavar="STUDY", help="a bundled study's name or a study file")
    study.add_argument("--seeds", type=int, help="sessions per cell (default: the study's)")
    study.add_argument(
        "--duration",
        type=float,
        help="simulated s of every session, replacing the study's (a quick look;"
        " the report says so)",
    )
    study.add_argument("--cells", nargs="+", help="the cells to run (default: the study's)")
    study.add_argument(
        "--single",
        type=int,
        help="sessions of the cells with a count of their own (the paper's conditions 1 and 4: 1)",
    )
    study.add_argument("--no-baseline", action="store_true", help="leave out the baseline cells")
    _study_options(study)


def _study_options(cmd: Any) -> None:
    cmd.add_argument("--first-seed", type=int, help="the first seed (default: the study's, or 0)")
    cmd.add_argument("--workers", type=int, help="local processes (default: CPU count)")
    cmd.add_argument("--scheduler", help="Dask scheduler address, to run on a cluster")
    cmd.add_argument(
        "--out",
        type=Path,
        metavar="DIR",
        help="study directory: results.jsonl, the table, the report, figures",
    )
    cmd.add_argument("--resume", action="store_true", help="continue the study in --out DIR")
    cmd.add_argument("--quiet", action="store_true", help="no progress line")
    cmd.add_argument(
        "--keep-runs",
        action="store_true",
        help="also write each session's trajectory and decisions.parquet to DIR/sessions/"
        " (about 1.8 MB per 3-minute session of one agent; cocreate plot reads them)",
    )
    cmd.add_argument(
        "--agent",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="a keyword of every co-creation agent (value as JSON); repeatable",
    )
    add_detector_options(cmd)


def main(args: argparse.Namespace) -> int:
    """Run one of :data:`COMMANDS`; returns the exit code."""
    if args.command == "plot":
        return _plot(args)
    from cocreate_ma import studies

    if args.command == "sweep":
        study = _sweep_study(args)
    else:
        from cocreate_ma.players import registry

        try:
            with registry.plugin_path(args.plugin_path):  # the players the file names
                study = studies.load(args.name)
        except studies.StudyFileError as exc:
            raise UserError(str(exc)) from exc
    options = RunOptions(
        seeds=args.seeds,
        first_seed=args.first_seed,
        duration_s=args.duration,
        cells=tuple(dict.fromkeys(getattr(args, "cells", None) or ())),
        single=getattr(args, "single", None),
        baselines=not getattr(args, "no_baseline", False),
        agent=agent_params(args.agent),
        detectors=tuple(args.detector),
        plugin_path=tuple(args.plugin_path),
        keep_runs=args.keep_runs,
    )
    _check(args, study, options)
    return _run(args, study, options)


def _check(args: argparse.Namespace, study: Study, options: RunOptions) -> None:
    for name in ("seeds", "single"):
        value = getattr(args, name, None)
        if value is not None and value <= 0:
            raise UserError(f"--{name} must be positive, got {value}")
    first = study.first_seed if options.first_seed is None else options.first_seed
    check_seeds(first, options.seeds or study.seeds, args.workers)
    if args.duration is not None:
        check_duration(args.duration)
    if args.keep_runs and args.out is None:
        raise UserError("--keep-runs needs --out DIR (where the sessions go)")
    if args.out is not None:
        from cocreate_ma.studies.results import StudyDirError, check_writable

        try:
            check_writable(args.out)
        except StudyDirError as exc:
            raise UserError(str(exc)) from exc


def _run(args: argparse.Namespace, study: Study, options: RunOptions) -> int:
    from cocreate_ma import studies
    from cocreate_ma.reports import study_report

    start = time.monotonic()
    try:
        jobs, results, failed = studies.run(
            study,
            options,
            out=args.out,
            resume=args.resume,
            workers=args.workers,
            scheduler=args.scheduler,
            quiet=args.quiet,
        )
    except studies.StudyError as exc:
        raise UserError(str(exc)) from exc
    numbers = study_report.analyse(study, results)
    report = None
    workers = (
        f"Dask scheduler {args.scheduler}"
        if args.scheduler
        else f"{args.workers or os.cpu_count()} local workers"
    )
    if args.out is not None:  # written before anything is printed: a closed pipe loses nothing
        meta = {"command": _command(args), "workers_text": workers, "duration_s": args.duration}
        report = study_report.write_report(
            args.out,
            study,
            results,
            failed,
            jobs,
            meta,
            workers=args.workers,
            scheduler=args.scheduler,
            numbers=numbers,
        )
    print(study_report.text(study, numbers))
    if args.command == "sweep":
        print("\n" + _diagnose_hint(args, study))
    if report is not None:
        print(
            f"report: {report} ({report.with_suffix('.html').name} beside it); "
            f"{time.monotonic() - start:.0f} s wall, {workers}"
        )
    return 0


def validate(path: str, plugin_path: Sequence[str]) -> int:
    """``cocreate validate`` of a study file: every problem, one line each; 0 if none."""
    from cocreate_ma import games, studies
    from cocreate_ma.players import registry
    from cocreate_ma.studies.job import check_jobs, register_detectors
    from cocreate_ma.studies.plan import check_games, check_seats

    try:
        with registry.plugin_path(plugin_path):
            study = studies.load(path)
            check_seats(study, plugin_path)
            options = RunOptions(seeds=1, single=1, plugin_path=tuple(plugin_path))
            jobs = studies.jobs(study, options)
            check_jobs(jobs)
            register_detectors(jobs[0])
            check_games(study, games.names())
    except studies.StudyFileError as exc:
        for error in exc.errors:
            print(f"cocreate: error: {error.line}", file=sys.stderr)
        return USER_ERROR
    except Exception as exc:  # a player or detector plugin the file names
        print(f"cocreate: error: {path}: {getattr(exc, 'line', None) or exc}", file=sys.stderr)
        return USER_ERROR
    cells = f"{len(study.cells)} cell{'s' if len(study.cells) != 1 else ''}"
    print(f"ok: {study.id}: {study.description or '(no description)'} ({cells})")
    return 0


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


def _sweep_study(args: argparse.Namespace) -> Study:
    """The sweep as a study: one cell per scenario, with the ``--seat`` players."""
    from cocreate_ma import scenario
    from cocreate_ma.players import registry as roster
    from cocreate_ma.studies import Cell

    overrides: list[Any] = [None, None]
    for text in args.seat:
        seat, player, params = _parse_seat(text)
        roster.build(player, params)  # a bad name or keyword fails here, in one line
        overrides[seat] = (player, params)
    cells: dict[str, Cell] = {}
    for name in args.scenarios:
        spec = scenario.load(name)
        if spec.id in cells:
            raise UserError(f"scenario {spec.id!r} given twice")
        cells[spec.id] = Cell(spec.id, name, seats=(overrides[0], overrides[1]))
    return Study(
        id="sweep",
        source="cocreate sweep",
        cells=cells,
        seeds=args.seeds,
        description="a sweep of " + ", ".join(cells),
    )


def _diagnose_hint(args: argparse.Namespace, study: Study) -> str:
    """The ``cocreate diagnose`` commands that show where these sessions stop."""
    flags = f" --seeds {args.seeds} --first-seed {args.first_seed or 0}"
    if args.duration is not None:
        flags += f" --duration {args.duration:g}"
    for cell in study.cells.values():
        for seat, override in enumerate(cell.seats):
            if override is not None:
                player, params = override
                flags += f" --seat{seat} {player}"
                flags += "".join(
                    f" --seat{seat}-param {k}={json.dumps(v)}" for k, v in params.items()
                )
        break  # every cell of a sweep has the same seats
    lines = [f"  cocreate diagnose {name}{flags}" for name in args.scenarios]
    where = f"\n  cocreate diagnose {args.out}" if args.out is not None else ""
    return "Where these sessions stop (the phase funnel):\n" + "\n".join(lines) + where


def _command(args: argparse.Namespace) -> str:
    """The command line that reproduces this study (add --resume to recompute it)."""
    words = ["cocreate", args.command]
    words += list(args.scenarios) if args.command == "sweep" else [args.name]
    for flag in ("seeds", "first_seed", "duration", "single", "workers"):
        value = getattr(args, flag, None)
        if value is not None:
            text = f"{value:g}" if isinstance(value, float) else str(value)
            words += [f"--{flag.replace('_', '-')}", text]
    words += ["--cells", *args.cells] if getattr(args, "cells", None) else []
    words += ["--no-baseline"] if getattr(args, "no_baseline", False) else []
    words += ["--keep-runs"] if args.keep_runs else []
    for seat in getattr(args, "seat", []):
        words += ["--seat", seat]
    for pair in args.agent:
        words += ["--agent", pair]
    for target in args.detector:
        words += ["--detector", target]
    for directory in args.plugin_path:
        words += ["--plugin-path", directory]
    words += ["--out", str(args.out)]
    return " ".join(shlex.quote(w) for w in words)

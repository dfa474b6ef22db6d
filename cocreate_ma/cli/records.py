"""``cocreate games`` and ``cocreate diagnose``: what recorded runs (or fresh sessions) show."""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

from cocreate_ma import games, scenario
from cocreate_ma.cli.common import (
    UserError,
    add_detector_options,
    check_duration,
    check_seeds,
    parse_pairs,
    register_detectors,
)
from cocreate_ma.players import registry as roster
from cocreate_ma.reports import run_summary

COMMANDS = ("games", "diagnose")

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


def add_parsers(sub: Any) -> None:
    """Add the ``games`` and ``diagnose`` subcommands to ``sub``."""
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
    add_detector_options(games_cmd)
    games_cmd.add_argument(
        "--list", action="store_true", help="list the detectors (no trajectory needed)"
    )
    diag = sub.add_parser("diagnose", help="where co-creation stops: the phase funnel")
    diag.add_argument(
        "targets",
        nargs="+",
        help="run directories, trajectory files or study directories (one funnel per cell);"
        " with --seeds, a scenario",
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
    add_detector_options(diag)


def main(args: argparse.Namespace) -> int:
    """Run ``games`` or ``diagnose``; return the exit code."""
    return _games(args) if args.command == "games" else _diagnose(args)


def _games(args: argparse.Namespace) -> int:
    from cocreate_ma.record.trajectory import Trajectory

    register_detectors(args)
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


def _diagnose(args: argparse.Namespace) -> int:
    from cocreate_ma.analysis import diagnose
    from cocreate_ma.analysis.funnel_table import format_funnel
    from cocreate_ma.record.trajectory import Trajectory

    register_detectors(args)
    seats: list[Any] = []
    for seat in (0, 1):
        alias, params = (
            getattr(args, f"seat{seat}"),
            parse_pairs(f"--seat{seat}-param", getattr(args, f"seat{seat}_param")),
        )
        if params and alias is None:
            raise UserError(f"--seat{seat}-param needs --seat{seat}")
        if alias is not None:
            roster.build(alias, params)  # a bad name or keyword fails here, in one line
        seats.append(None if alias is None else (alias, params))
    if args.seeds is None:
        if any(s is not None for s in seats) or args.duration is not None:
            raise UserError("--seat0, --seat1 and --duration need --seeds (to run sessions)")
        groups: list[tuple[str, list[Any], list[Any]]] = []
        runs: list[str] = []
        for target in args.targets:
            if (Path(target) / "results.jsonl").is_file():
                groups += _study_groups(target)
            elif Path(target).exists():
                runs.append(target)
            else:
                raise UserError(
                    f"{target}: no run directory, trajectory file or study directory "
                    "(to run sessions of a scenario, give --seeds)"
                )
        if runs:
            funnels = [diagnose.diagnose(Trajectory.load(t)) for t in runs]
            title = f"{len(funnels)} trajectories" if len(funnels) > 1 else runs[0]
            groups.insert(0, (title, funnels, list(runs)))
    else:
        groups = [_diagnose_sessions(args, tuple(seats))]
    if args.json:
        out = [
            {"title": t, "aggregate": diagnose.aggregate(f), "sources": s, "sessions": f}
            for t, f, s in groups
        ]
        print(json.dumps(out[0] if len(out) == 1 else out, indent=1))
        return 0
    for i, (title, funnels, _) in enumerate(groups):
        print(("\n" if i else "") + title)
        print(format_funnel(diagnose.aggregate(funnels)))
    return 0


def _study_groups(directory: str) -> list[tuple[str, list[Any], list[Any]]]:
    """A study directory's funnels, one group per cell: (title, funnels, sources)."""
    from cocreate_ma.studies import results

    by: dict[str, list[Any]] = {}
    for r in results.load(directory):
        by.setdefault(r.label, []).append(r)
    if not by:
        raise UserError(f"{directory}: the study holds no finished session yet")
    return [
        (
            f"{directory}: {label} ({' vs '.join(group[0].seats)}, {len(group)} sessions)",
            [dict(r.diagnose) for r in group],
            [f"seed {r.seed}" for r in group],
        )
        for label, group in by.items()
    ]


def _diagnose_sessions(args: argparse.Namespace, seats: Any) -> tuple[str, list[Any], list[Any]]:
    from cocreate_ma.studies import Job, run_jobs

    if len(args.targets) != 1:
        raise UserError("--seeds runs one scenario: give exactly one")
    if args.seeds <= 0:
        raise UserError(f"--seeds must be positive, got {args.seeds}")
    check_seeds(args.first_seed, args.seeds, args.workers)
    if args.duration is not None:
        check_duration(args.duration)
    spec = scenario.load(args.targets[0])
    seeds = range(args.first_seed, args.first_seed + args.seeds)
    jobs = [
        Job(
            args.targets[0],
            s,
            label=spec.id,
            duration_s=args.duration,
            seats=seats,
            detectors=tuple(args.detector),
            plugin_path=tuple(args.plugin_path),
        )
        for s in seeds
    ]

    from cocreate_ma.studies.progress import Progress

    progress = Progress([1.0] * len(jobs))
    results = run_jobs(
        jobs,
        workers=args.workers,
        scheduler=args.scheduler,
        on_result=lambda i, _: progress.update(i),
    )
    progress.close()
    names = " vs ".join(results[0].seats) if results else ""
    title = f"{spec.id} ({names}), seeds {seeds.start}-{seeds.stop - 1}"
    if args.duration is not None:
        title += f", {args.duration:g} s sessions"
    return title, [dict(r.diagnose) for r in results], [f"seed {r.seed}" for r in results]

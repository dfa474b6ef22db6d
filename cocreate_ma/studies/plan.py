"""A study's sessions: :func:`jobs` turns a :class:`~.definition.Study` and run options into jobs.

The options a command gives replace the study's own (seeds, first seed,
duration), choose cells, leave out baselines, and pass keywords to every
co-creation agent seat. Seeds follow the study's rule (its module docstring):
shared, or a block per cell in file order.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

from cocreate_ma.studies.definition import Cell, Study
from cocreate_ma.studies.files import StudyFileError
from cocreate_ma.studies.job import Job, SeatOverride
from cocreate_ma.suggest import did_you_mean

__all__ = ["AGENT_PLAYERS", "RunOptions", "cells_to_run", "jobs", "seeds", "with_agent"]

#: The players that take the co-creation agent's keywords (``--agent KEY=VALUE``).
AGENT_PLAYERS = ("cocreation_agent", "no_habituation_agent")


@dataclass(frozen=True)
class RunOptions:
    """What a command changes of a study for one run.

    Attributes:
        seeds: Sessions per cell, or None for the study's.
        first_seed: The first seed, or None for the study's.
        duration_s: Every session's simulated seconds, or None for the study's.
        cells: The cells to run, or () for the study's default cells.
        single: Sessions of the cells with a fixed count, or None for theirs.
        baselines: Run the baseline cells.
        agent: Keywords of every co-creation agent seat.
        detectors: More plugin detectors (``"module:attr"``).
        plugin_path: More directories to find them in.
        keep_runs: Record every session (trajectory and snapshots) in the
            study directory's ``sessions/``.
    """

    seeds: int | None = None
    first_seed: int | None = None
    duration_s: float | None = None
    cells: tuple[str, ...] = ()
    single: int | None = None
    baselines: bool = True
    agent: Mapping[str, Any] = field(default_factory=dict)
    detectors: tuple[str, ...] = ()
    plugin_path: tuple[str, ...] = ()
    keep_runs: bool = False


def cells_to_run(study: Study, options: RunOptions) -> list[Cell]:
    """The cells a run covers, in the study's order.

    Raises:
        StudyFileError: A named cell the study does not have, or no cell left.
    """
    for name in options.cells:
        if name not in study.cells:
            raise StudyFileError(
                study.source,
                "",
                f"--cells: no cell {name!r}{did_you_mean(name, study.cells)} "
                f"(cells: {', '.join(study.cells)})",
            )
    names = set(options.cells or study.default_cells or study.cells)
    chosen = [
        c for c in study.cells.values() if c.name in names and (options.baselines or not c.baseline)
    ]
    if not chosen:
        raise StudyFileError(
            study.source,
            "",
            "no cell to run: the chosen cells are all baselines, left out by --no-baseline",
        )
    return chosen


def seeds(study: Study, options: RunOptions = RunOptions()) -> dict[str, list[int]]:
    """Cell -> its seeds, for every cell of the study."""
    n = options.seeds or study.seeds
    first = study.first_seed if options.first_seed is None else options.first_seed

    def count(cell: Cell) -> int:
        if cell.sessions is None:
            return n
        return options.single if options.single is not None else cell.sessions

    out: dict[str, list[int]] = {}
    start = first
    for cell in study.cells.values():
        if study.shared_seeds:
            out[cell.name] = list(range(first, first + count(cell)))
        elif cell.seeds_of is None:
            out[cell.name] = list(range(start, start + count(cell)))
            start += count(cell)
    for cell in study.cells.values():
        if cell.seeds_of is not None and not study.shared_seeds:
            out[cell.name] = out[cell.seeds_of]
    return {name: out[name] for name in study.cells}


def with_agent(
    override: SeatOverride, scenario_seat: Any, extra: Mapping[str, Any]
) -> SeatOverride:
    """A seat with ``extra`` agent keywords added, if a co-creation agent sits in it."""
    if not extra:
        return override
    if override is None:
        if scenario_seat.player not in AGENT_PLAYERS:
            return None
        override = (scenario_seat.player, dict(scenario_seat.params))
    if override[0] not in AGENT_PLAYERS:
        return override
    return (override[0], {**override[1], **extra})


def jobs(
    study: Study, options: RunOptions = RunOptions(), sessions_dir: str | None = None
) -> list[Job]:
    """One job per (cell, seed), for the cells of :func:`cells_to_run`.

    Args:
        study: The study.
        options: What the run changes.
        sessions_dir: The study directory, where sessions are recorded (with
            snapshots) as they run: every one with ``options.keep_runs``, and
            with the study's ``representatives`` a cell's single session.

    Raises:
        StudyFileError: A named cell the study does not have.
    """
    from cocreate_ma import scenario

    chosen = cells_to_run(study, options)
    cell_seeds = seeds(study, options)
    duration = options.duration_s if options.duration_s is not None else study.duration_s
    out = []
    for cell in chosen:
        spec = scenario.load(cell.scenario)
        seats = tuple(
            with_agent(o, s, options.agent) for o, s in zip(cell.seats, spec.seats, strict=True)
        )
        single = study.representatives and len(cell_seeds[cell.name]) == 1
        record = sessions_dir is not None and (options.keep_runs or single)
        for seed in cell_seeds[cell.name]:
            out.append(
                Job(
                    cell.scenario,
                    seed,
                    label=cell.name,
                    duration_s=duration,
                    seats=(seats[0], seats[1]),
                    world=cell.world,
                    out_dir=f"{sessions_dir}/{session_dir(cell.name, seed)}" if record else None,
                    decisions=record,
                    detectors=(*study.detectors, *options.detectors),
                    plugin_path=(*study.plugin_path, *options.plugin_path),
                )
            )
    return out


def session_dir(label: str, seed: int) -> str:
    """Where a study keeps a recorded session, relative to its directory."""
    return f"sessions/{label.replace(' ', '_').replace('/', '_')}-seed{seed}"


def check_seats(study: Study, plugin_path: Sequence[str] = ()) -> None:
    """Build every seat override of every cell once, so a bad parameter names its key.

    ``plugin_path``: more directories to find players in, besides the study's.

    Raises:
        StudyFileError: A player that rejects its parameters (file, key, reason).
    """
    from cocreate_ma.players import registry

    with registry.plugin_path([*study.plugin_path, *plugin_path]):
        for cell in study.cells.values():
            for i, override in enumerate(cell.seats):
                if override is None:
                    continue
                try:
                    registry.build(override[0], dict(override[1]))
                except registry.PlayerError as exc:
                    key = f"cells.{cell.name}.seats.seat_{i}.params"
                    raise StudyFileError(study.source, key, str(exc)) from exc


def check_games(study: Study, names: Sequence[str]) -> None:
    """Every game the study names is one of ``names`` (the registry's, plugins loaded).

    The cells' own games, the games of the contrasts and the references' counts.

    Raises:
        StudyFileError: A game no detector has.
    """
    known = [*names, "any"]
    for i, analysis in enumerate(study.analyses):
        for game in analysis.games if analysis.games != ("each",) else ():
            if game not in known:
                hint = did_you_mean(game, known)
                raise StudyFileError(
                    study.source, f"analyses[{i}].games", f"no detector of game {game!r}{hint}"
                )
    for cell in study.cells.values():
        for game in cell.reference or {}:
            if game != "n" and game not in known:
                hint = did_you_mean(game, known)
                raise StudyFileError(
                    study.source,
                    f"cells.{cell.name}.reference.{game}",
                    f"no detector of game {game!r}{hint}",
                )
    for cell in study.cells.values():
        if cell.game is not None and cell.game not in names:
            raise StudyFileError(
                study.source,
                f"cells.{cell.name}.game",
                f"no detector of game {cell.game!r}{did_you_mean(cell.game, names)}",
            )

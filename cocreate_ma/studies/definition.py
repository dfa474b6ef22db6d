"""A study as data: cells (each a scenario with seat overrides), seeds, measures, analyses.

A study file is TOML, as strict as a scenario file: every key is known,
every value checked, and every error names the file, the key and the
reason. It runs no code except the players and detectors it names. The
format::

    [study]
    description = "..."
    seeds = 20              # sessions per cell (cocreate study --seeds replaces it)
    first_seed = 0
    duration_s = 180.0      # every session's duration; omitted: each scenario's own
    shared_seeds = true     # every cell runs the same seeds (the same participants)
    default_cells = [...]   # the cells run unless --cells names others; omitted: all
    measures = ["any", "games", "out_of_play", "second_cycle"]   # the table's columns
    detectors = ["mygames:detect"]   # plugin detectors, besides the registered ones
    plugin_path = ["plugins"]        # where to look for them (relative to the file)

    [cells.fast]            # one table per cell, in table order
    scenario = "paper_condition_2"   # a name, or a file (relative to this one)
    world = "afford"        # a named world instead of the scenario's (its [env] keys kept)
    description = "..."
    sessions = 1            # a fixed count (cocreate study --single replaces it)
    seeds_of = "other"      # with shared_seeds = false: that cell's seeds
    baseline = true         # left out by cocreate study --no-baseline
    game = "passing"        # the cell's own game (measure "own_game")
    reference = { n = 5, passing = 1, any = 1 }   # counts of another study (the paper)
    [cells.fast.seats.seat_0]                    # who sits there instead of the scenario's
    player = "cocreation_agent"
    params = { preset = "fast" }

    [[analyses]]            # contrast, second_cycle or entropy (cocreate_ma.studies.analyses)
    kind = "contrast"
    higher = "fast"
    lower = "slow"
    games = ["any"]         # or ["each"]: any and every game

    [report]
    title = "..."
    representatives = true  # record and draw one session per cell (the longest run)
    entropy_cells = ["fast", "slow"]   # the cells of the entropy-over-time figure

Seeds: with ``shared_seeds`` every cell runs ``first_seed`` ... (its count);
without it, each cell that has no ``seeds_of`` takes the next block of seeds
in file order, so its sessions meet other participants, and ``seeds_of``
names a cell with a block of its own. A study with shared seeds grows when
it is resumed with more seeds; one without them cannot (its blocks move with
the count), so it is run anew.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any

from cocreate_ma.studies.job import SeatOverride

__all__ = ["Analysis", "Cell", "Study"]


@dataclass(frozen=True)
class Cell:
    """One condition of a study: a scenario, with other players in some seats.

    Attributes:
        name: Its name (the table's row, every session's ``label``).
        scenario: The scenario's name or path.
        world: A named world (:data:`~cocreate_ma.world.config.WORLD_PRESETS`)
            instead of the scenario's, or None for the scenario's own.
        seats: Per seat, None (the scenario's player) or (player, params).
        description: One line for the report.
        sessions: A fixed number of sessions, or None for the study's ``seeds``.
        seeds_of: Another cell whose seeds this one runs (``shared_seeds = false``).
        baseline: A baseline cell, left out on request.
        game: The cell's own game, for the ``own_game`` measure.
        reference: Counts from elsewhere (``n`` and per game), shown beside.
    """

    name: str
    scenario: str
    seats: tuple[SeatOverride, SeatOverride] = (None, None)
    world: str | None = None
    description: str = ""
    sessions: int | None = None
    seeds_of: str | None = None
    baseline: bool = False
    game: str | None = None
    reference: Mapping[str, int] | None = None


@dataclass(frozen=True)
class Analysis:
    """A test across cells (:mod:`cocreate_ma.studies.analyses`).

    Attributes:
        kind: ``contrast``, ``second_cycle`` or ``entropy``.
        higher: The cell expected higher (contrast, entropy).
        lower: The cell it is compared with.
        games: ``contrast``: the games tested (``"any"``, names, or ``"each"``).
        cells: ``second_cycle``: the cells pooled (empty: all).
    """

    kind: str
    higher: str | None = None
    lower: str | None = None
    games: tuple[str, ...] = ("any",)
    cells: tuple[str, ...] = ()


@dataclass(frozen=True)
class Study:
    """A study: its cells, seeds, measures, analyses and report (see the module docstring).

    Attributes:
        id: Its name (the file's stem).
        source: The file it was read from.
        cells: Cell name -> cell, in table order.
        description: One line.
        seeds: Sessions per cell.
        first_seed: The first seed.
        duration_s: Every session's simulated seconds, or None for each scenario's.
        shared_seeds: Every cell runs the same seeds.
        default_cells: The cells run when none are named.
        measures: The table's measures (:data:`cocreate_ma.studies.table.MEASURES`).
        analyses: The tests across cells.
        detectors: Plugin detectors (``"module:attr"``).
        plugin_path: Directories to find them in.
        title: The report's title.
        representatives: Record and draw one session per cell in the report.
        entropy_cells: The cells of the entropy-over-time figure (empty: none).
    """

    id: str
    source: str
    cells: Mapping[str, Cell]
    description: str = ""
    seeds: int = 20
    first_seed: int = 0
    duration_s: float | None = None
    shared_seeds: bool = True
    default_cells: tuple[str, ...] = ()
    measures: tuple[str, ...] = ("any", "games", "out_of_play", "second_cycle")
    analyses: tuple[Analysis, ...] = ()
    detectors: tuple[str, ...] = ()
    plugin_path: tuple[str, ...] = ()
    title: str = ""
    representatives: bool = False
    entropy_cells: tuple[str, ...] = field(default=())

    def as_dict(self) -> dict[str, Any]:
        """Plain data: what ``study.json`` records of the study."""
        return {
            "id": self.id,
            "source": self.source,
            "description": self.description,
            "cells": {
                name: {
                    "scenario": c.scenario,
                    "seats": [None if s is None else [s[0], dict(s[1])] for s in c.seats],
                    **({"reference": dict(c.reference)} if c.reference is not None else {}),
                    **({"game": c.game} if c.game else {}),
                }
                for name, c in self.cells.items()
            },
            "measures": list(self.measures),
            "title": self.title,
            "entropy_cells": list(self.entropy_cells),
        }


def frozen(mapping: Mapping[str, Any]) -> Mapping[str, Any]:
    """A read-only copy of ``mapping``."""
    return MappingProxyType(dict(mapping))

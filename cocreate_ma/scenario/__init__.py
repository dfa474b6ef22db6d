"""Scenario files: TOML in, frozen and checked specifications out.

Owns the specification (:mod:`.spec`), every check of a file with the
did-you-mean messages (:mod:`.checks`) and finding and reading files by name
or path (:mod:`.files`); this package re-exports what users call
(``scenario.load(name)``). May import :mod:`cocreate_ma.players`,
:mod:`cocreate_ma.environment` and below.
"""

from cocreate_ma.scenario.files import available, bundled, find, load, parse, search_path
from cocreate_ma.scenario.spec import (
    ENV_PATH_VAR,
    MAX_DURATION_S,
    MAX_SEED,
    Scenario,
    ScenarioError,
    SeatSpec,
)

__all__ = [
    "ENV_PATH_VAR",
    "MAX_DURATION_S",
    "MAX_SEED",
    "Scenario",
    "ScenarioError",
    "SeatSpec",
    "available",
    "bundled",
    "find",
    "load",
    "parse",
    "search_path",
]

"""What the ``cocreate`` commands share: the user's mistake, and checks of common options."""

from __future__ import annotations

import json
import math
from collections.abc import Sequence
from typing import Any

from cocreate_ma import scenario

#: The exit code of a user's mistake (as argparse's).
USER_ERROR = 2


class UserError(Exception):
    """A mistake of the user's: reported in one line, exit code 2."""


def parse_pairs(option: str, pairs: Sequence[str]) -> dict[str, Any]:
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


def agent_params(pairs: Sequence[str]) -> dict[str, Any]:
    """``--agent KEY=VALUE`` pairs as keyword arguments, checked on a real agent."""
    from cocreate_ma.agent import CoCreationAgent

    params = parse_pairs("--agent", pairs)
    if "preset" in params:
        raise UserError("--agent preset=...: the conditions set the preset")
    try:
        CoCreationAgent(**params)
    except (TypeError, ValueError) as exc:
        raise UserError(f"--agent {' '.join(pairs)}: {exc}") from exc
    return params


def check_duration(duration: float) -> None:
    """Refuse a ``--duration`` that is not finite or lies outside [0.05 s, 24 h]."""
    # 20 Hz is the default control rate; the env repeats the check with the scenario's.
    if not (math.isfinite(duration) and 0.05 <= duration <= scenario.MAX_DURATION_S):
        raise UserError(
            f"--duration must be a finite number of seconds in [0.05, "
            f"{scenario.MAX_DURATION_S:g}] (24 h, as in scenario files), got {duration}"
        )


def check_seeds(first_seed: int, count: int, workers: int | None) -> None:
    """Refuse ``count`` seeds from ``first_seed`` outside the files' range, or workers < 1."""
    if first_seed < 0 or first_seed + count > scenario.MAX_SEED:
        raise UserError(
            f"--first-seed: seeds must lie in [0, {scenario.MAX_SEED}] (as in scenario files),"
            f" got {first_seed}"
        )
    if workers is not None and workers < 1:
        raise UserError(f"--workers must be >= 1, got {workers}")


def add_detector_options(parser: Any) -> None:
    """``--detector MODULE:ATTR`` and ``--plugin-path DIR``: for the commands that report games."""
    parser.add_argument(
        "--detector",
        action="append",
        default=[],
        metavar="MODULE:ATTR",
        help="also run this detector function (e.g. mygames:detect; the working directory"
        " is searched, as for players); repeatable",
    )
    parser.add_argument(
        "--plugin-path",
        action="append",
        default=[],
        metavar="DIR",
        help="also look for --detector modules in DIR (repeatable; see COCREATE_PLUGIN_PATH)",
    )


def register_detectors(args: Any) -> None:
    """Load and register the ``--detector`` plugins of ``args`` (a bad one is a UserError)."""
    from cocreate_ma import games
    from cocreate_ma.players import registry

    with registry.plugin_path(args.plugin_path):
        for target in args.detector:
            try:
                name, detector = games.load(target)
            except games.DetectorError as exc:
                raise UserError(str(exc)) from exc
            games.register(name, detector)

"""Scenario validation: parsed TOML data -> a :class:`~cocreate_ma.scenario.spec.Scenario`.

Every check of :mod:`cocreate_ma.scenario.spec`'s file format: known keys (an
unknown one names the nearest valid key), types, finite numbers within
their ranges, nesting depth, and the world's relational checks. All errors
of a file are collected (``ScenarioError.errors``) where one does not hide
the others.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from types import MappingProxyType
from typing import Any

from cocreate_ma.players import registry as roster
from cocreate_ma.scenario.spec import (
    BALL_STARTS,
    MAX_DEPTH,
    MAX_DURATION_S,
    MAX_SEED,
    SEAT_KEYS,
    SEATS,
    TOP_KEYS,
    WORLD_RANGES,
    Scenario,
    ScenarioError,
    SeatSpec,
)
from cocreate_ma.suggest import did_you_mean
from cocreate_ma.world.config import MAX_SUBSTEPS
from cocreate_ma.world.events import EventConfig


def _unknown(source: str, prefix: str, keys: Any, valid: set[str]) -> None:
    """Raise for the table's unknown keys, all of them (one error each)."""
    valid_list = ", ".join(sorted(valid))
    errors = [
        ScenarioError(
            source, prefix + key, f"unknown key{did_you_mean(key, valid)} (valid: {valid_list})"
        )
        for key in keys
        if key not in valid
    ]
    if len(errors) == 1:
        raise errors[0]
    if errors:
        raise ScenarioError.of(errors)


def _table(source: str, key: str, value: Any) -> dict[str, Any]:
    if not isinstance(value, dict):
        raise ScenarioError(source, key, f"must be a table, got {type(value).__name__} {value!r}")
    return value


def _number(source: str, key: str, value: Any, low: float, high: float, integer: bool) -> Any:
    kind = "an integer" if integer else "a number"
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise ScenarioError(source, key, f"must be {kind}, got {type(value).__name__} {value!r}")
    if integer and not isinstance(value, int):
        raise ScenarioError(source, key, f"must be an integer, got {value!r}")
    if not low <= value <= high:
        raise ScenarioError(source, key, f"{value!r} is out of range [{low}, {high}]")
    return value if integer else float(value)


def _typed_fields(source: str, prefix: str, table: Mapping[str, Any], cls: type) -> dict[str, Any]:
    """Check values against a dataclass's field types (int / float / str / bool)."""
    fields_ = {f.name: f for f in dataclasses.fields(cls)}
    out: dict[str, Any] = {}
    for key, value in table.items():
        kind = str(fields_[key].type)
        if kind == "bool":
            if not isinstance(value, bool):
                raise ScenarioError(source, prefix + key, f"must be true or false, got {value!r}")
            out[key] = value
        elif kind in ("int", "float"):
            out[key] = _number(source, prefix + key, value, -1e12, 1e12, kind == "int")
        else:
            out[key] = value
    return out


def _env(source: str, table: Mapping[str, Any]) -> dict[str, Any]:
    """The env table; every key is checked, and all its errors are raised together."""
    from cocreate_ma.world.config import WorldConfig, unknown_world, world_preset

    errors: list[ScenarioError] = []

    def attempt(check: Any, *args: Any) -> Any:
        try:
            return check(*args)
        except ScenarioError as exc:
            errors.extend(exc.errors)
            return None

    env_keys = {"ball_start", "posture_jitter", "world"}
    world_keys = {f.name for f in dataclasses.fields(WorldConfig)}
    attempt(_unknown, source, "env.", table, env_keys | world_keys)
    out: dict[str, Any] = {}
    if "ball_start" in table:
        value = table["ball_start"]
        if value in BALL_STARTS:
            out["ball_start"] = value
        else:
            errors.append(
                ScenarioError(
                    source, "env.ball_start", f"{value!r} is not one of {', '.join(BALL_STARTS)}"
                )
            )
    name = table.get("world", "default")
    if not isinstance(name, str):
        reason = f"must be a world's name, got {type(name).__name__} {name!r}"
        errors.append(ScenarioError(source, "env.world", reason))
        name = "default"
    elif reason := unknown_world(name):
        errors.append(ScenarioError(source, "env.world", reason))
        name = "default"
    elif "world" in table:
        out["world"] = name
    if "posture_jitter" in table:
        jitter = attempt(
            _number, source, "env.posture_jitter", table["posture_jitter"], 0.0, 0.2, False
        )
        if jitter is not None:
            out["posture_jitter"] = jitter
    world: dict[str, Any] = {}
    for key in table:  # one key at a time, so one bad value hides no other
        if key in world_keys:
            typed = attempt(_typed_fields, source, "env.", {key: table[key]}, WorldConfig)
            if typed is not None:
                world.update(typed)
    for key, value in world.items():
        if key in WORLD_RANGES:
            attempt(
                _number, source, f"env.{key}", value, *WORLD_RANGES[key], isinstance(value, int)
            )
    if errors:
        raise ScenarioError.of(errors)
    # The world's own checks relate keys to each other, so they need every key valid.
    try:
        config = world_preset(name, **world)
    except ValueError as exc:
        bad = next((k for k in world if k in str(exc)), "")
        raise ScenarioError(source, f"env.{bad}" if bad else "env", str(exc)) from None
    if config.substeps > MAX_SUBSTEPS:
        raise ScenarioError(
            source,
            "env.physics_hz",
            f"{config.physics_hz} is more than {MAX_SUBSTEPS} physics steps per control step "
            f"(control_hz {config.control_hz})",
        )
    return {**out, **world}


def _events(source: str, table: Mapping[str, Any]) -> dict[str, Any]:
    _unknown(source, "events.", table, {f.name for f in dataclasses.fields(EventConfig)})
    out = _typed_fields(source, "events.", table, EventConfig)
    for key, value in out.items():
        if key != "turn_cos" and value < 0:
            raise ScenarioError(source, f"events.{key}", f"must not be negative, got {value!r}")
    return out


def seat(source: str, name: str, value: Any, within: str = "seats") -> SeatSpec:
    """Check one seat's table (``player``, ``params``) found at ``<within>.<name>``.

    Raises:
        ScenarioError: An unknown key, a missing or unknown player, or
            parameters the player does not take (naming the key).
    """
    prefix = f"{within}.{name}"
    table = _table(source, prefix, value)
    _unknown(source, prefix + ".", table, SEAT_KEYS)
    if "player" not in table:
        raise ScenarioError(source, prefix + ".player", "missing: every seat names its player")
    player = table["player"]
    if not isinstance(player, str) or not player:
        raise ScenarioError(
            source, prefix + ".player", f"must be a non-empty string, got {player!r}"
        )
    params = _table(source, prefix + ".params", table.get("params", {}))
    try:
        factory = roster.resolve(player)
    except roster.PlayerError as exc:
        raise ScenarioError(source, prefix + ".player", str(exc)) from None
    try:
        roster.check_params(factory, params)
    except roster.PlayerError as exc:
        raise ScenarioError(source, prefix + ".params", str(exc)) from None
    return SeatSpec(player, MappingProxyType(dict(params)), source=source, key=prefix)


def _path_text(path: tuple[str | int, ...]) -> str:
    parts = [f"[{p}]" if isinstance(p, int) else f".{p}" for p in path]
    text = "".join(parts).lstrip(".")
    return text if len(parts) <= 8 else "".join(parts[:6]).lstrip(".") + "..."


def _structure(source: str, data: Mapping[str, Any]) -> list[ScenarioError]:
    """Nesting depth and finite numbers everywhere, checked without recursion."""
    errors: list[ScenarioError] = []
    stack: list[tuple[tuple[str | int, ...], Any]] = [((), data)]
    while stack:
        path, value = stack.pop()
        if isinstance(value, float) and not math.isfinite(value):
            errors.append(ScenarioError(source, _path_text(path), f"must be finite, got {value}"))
        elif isinstance(value, dict | list):
            if len(path) > MAX_DEPTH:
                errors.append(
                    ScenarioError(
                        source, _path_text(path), f"nested deeper than {MAX_DEPTH} levels"
                    )
                )
                continue
            items = value.items() if isinstance(value, dict) else enumerate(value)
            stack.extend(((*path, k), v) for k, v in reversed(list(items)))
    return errors


def validate(data: Mapping[str, Any], source: str, scenario_id: str) -> Scenario:
    """Validate parsed TOML data into a :class:`Scenario`.

    Every section is checked even after one fails, so the error lists every
    problem at once.

    Raises:
        ScenarioError: The first problem found (file, key, reason); its
            ``errors`` holds all of them.
    """
    if "cells" in data and "seats" not in data:
        raise ScenarioError(source, "", "a study file, not a scenario: run it with cocreate study")
    structural = _structure(source, data)
    if any(e.reason.startswith("nested deeper") for e in structural):
        raise ScenarioError.of(structural)
    # A number that is not finite is one error among others: the sections are
    # still checked, and their errors at the same key are not told twice.
    errors: list[ScenarioError] = list(structural)

    def checked(check: Any, *args: Any, default: Any = None) -> Any:
        try:
            return check(*args)
        except ScenarioError as exc:
            told = {e.key for e in errors}
            errors.extend(e for e in exc.errors if e.key not in told)
            return default

    checked(_unknown, source, "", data, TOP_KEYS)
    description = checked(_description, source, data, default="")
    duration = checked(_duration, source, data, default=None)
    seed = checked(_number, source, "seed", data.get("seed", 0), 0, MAX_SEED, True, default=0)
    env = checked(_env, source, checked(_table, source, "env", data.get("env", {}), default={}))
    if env is not None and duration is not None:
        control_hz = env.get("control_hz", 20)
        if duration * control_hz < 0.5:
            errors.append(
                ScenarioError(
                    source,
                    "duration_s",
                    f"{duration!r} is shorter than one control step (1/{control_hz})",
                )
            )
    events_table = checked(_table, source, "events", data.get("events", {}), default={})
    events = checked(_events, source, events_table, default={})
    seats = checked(_seats, source, data, default=None)
    if isinstance(seats, list):  # the seats' own errors
        told = {e.key for e in errors}
        errors.extend(e for seat in seats for e in seat.errors if e.key not in told)
        seats = None
    meta = checked(_table, source, "meta", data.get("meta", {}), default={})
    if errors:
        raise ScenarioError.of(errors)
    return Scenario(
        id=scenario_id,
        source=source,
        description=description,
        duration_s=duration,
        seed=seed,
        env=MappingProxyType(env),
        events=MappingProxyType(events),
        seats=seats,
        meta=MappingProxyType(dict(meta)),
    )


def _description(source: str, data: Mapping[str, Any]) -> str:
    if "description" not in data:
        raise ScenarioError(source, "description", "missing: say in one line what this is")
    description = data["description"]
    if not isinstance(description, str):
        raise ScenarioError(
            source, "description", f"must be a string, got {type(description).__name__}"
        )
    if not description.strip():
        raise ScenarioError(source, "description", "empty: say in one line what this is")
    return description.strip()


def _duration(source: str, data: Mapping[str, Any]) -> float:
    if "duration_s" not in data:
        raise ScenarioError(source, "duration_s", "missing: how many simulated seconds")
    value: float = _number(source, "duration_s", data["duration_s"], 1e-3, MAX_DURATION_S, False)
    return value


def _seats(source: str, data: Mapping[str, Any]) -> tuple[SeatSpec, SeatSpec] | list[ScenarioError]:
    """Both seats, or the errors of either."""
    seats_table = _table(source, "seats", data.get("seats", {}))
    _unknown(source, "seats.", seats_table, set(SEATS))
    errors: list[ScenarioError] = []
    specs: list[SeatSpec] = []
    for name in SEATS:
        try:
            if name not in seats_table:
                raise ScenarioError(source, f"seats.{name}", "missing: both seats must be filled")
            specs.append(seat(source, name, seats_table[name]))
        except ScenarioError as exc:
            errors.append(exc)
    return errors if errors else (specs[0], specs[1])

"""Scenario files (TOML) -> frozen, validated dataclasses.

A scenario is the world plus who sits where::

    description = "The co-creation agent and a person who passes the ball back."
    duration_s = 180.0        # simulated seconds (> 0)
    seed = 0                  # default seed (>= 0); `cocreate run --seed` overrides

    [env]                     # CoCreationEnv / WorldConfig keywords (all optional)
    ball_start = "seat_0"     # seat_0 | seat_1 | middle | random
    control_hz = 20

    [events]                  # EventConfig thresholds (all optional)

    [seats.seat_0]
    player = "cocreation_agent"          # alias, "module:attr", or plugin alias
    params = { preset = "fast" }         # keyword parameters of the player

    [seats.seat_1]
    player = "responsive_passer"

    [meta]                    # free-form notes (kept in the trajectory sidecar)

Every error names the file, the key and the reason; an unknown key also
names the nearest valid one. A scenario is found by path, by name in the
directories of ``COCREATE_SCENARIO_PATH`` (``os.pathsep``-separated), or by
name among the bundled ones (package ``scenarios``). The file stem is the id.
"""

from __future__ import annotations

import dataclasses
import difflib
import os
import tomllib
from collections.abc import Mapping
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from types import MappingProxyType
from typing import TYPE_CHECKING, Any

from cocreate_ma import roster
from cocreate_ma.events import EventConfig
from cocreate_ma.interfaces import Player

if TYPE_CHECKING:
    from cocreate_ma.environment import CoCreationEnv

ENV_PATH_VAR = "COCREATE_SCENARIO_PATH"
SEATS = ("seat_0", "seat_1")
BALL_STARTS = ("seat_0", "seat_1", "middle", "random")
TOP_KEYS = {"description", "duration_s", "seed", "env", "events", "seats", "meta"}
SEAT_KEYS = {"player", "params"}


class ScenarioError(ValueError):
    """A scenario that cannot be found or is malformed.

    Args:
        source: The file (or name) the error is about.
        key: The dotted key, or "" for the file as a whole.
        reason: What is wrong.
    """

    def __init__(self, source: str, key: str, reason: str) -> None:
        self.source, self.key, self.reason = source, key, reason
        where = f"{source}: {key}: " if key else f"{source}: "
        super().__init__(where + reason)


@dataclass(frozen=True)
class SeatSpec:
    """Who sits in a seat: a player name and its keyword parameters."""

    player: str
    params: Mapping[str, Any] = field(default_factory=lambda: MappingProxyType({}))

    def build(self) -> Player:
        """Build the player."""
        return roster.build(self.player, dict(self.params))


@dataclass(frozen=True)
class Scenario:
    """A parsed, validated scenario (frozen data).

    Attributes:
        id: The file stem.
        source: Where it was read from.
        description: One line for people.
        duration_s: Simulated seconds.
        seed: Default seed.
        env: Keyword arguments of the env (CoCreationEnv and WorldConfig).
        events: Keyword arguments of EventConfig.
        seats: The two seats.
        meta: Free-form notes.
    """

    id: str
    source: str
    description: str
    duration_s: float
    seed: int
    env: Mapping[str, Any]
    events: Mapping[str, Any]
    seats: tuple[SeatSpec, SeatSpec]
    meta: Mapping[str, Any]

    def make_env(self, duration_s: float | None = None, **overrides: Any) -> CoCreationEnv:
        """Build the env this scenario describes."""
        from cocreate_ma.environment import CoCreationEnv

        kwargs = {**self.env, **overrides}
        return CoCreationEnv(
            duration_s=self.duration_s if duration_s is None else duration_s,
            events=EventConfig(**self.events),
            **kwargs,
        )

    def make_players(self) -> list[Player]:
        """Build both seats' players."""
        return [seat.build() for seat in self.seats]

    def as_dict(self) -> dict[str, Any]:
        """Plain data (for the trajectory sidecar)."""
        return {
            "id": self.id,
            "source": self.source,
            "description": self.description,
            "duration_s": self.duration_s,
            "seed": self.seed,
            "env": dict(self.env),
            "events": dict(self.events),
            "seats": {
                name: {"player": s.player, "params": dict(s.params)}
                for name, s in zip(SEATS, self.seats, strict=True)
            },
            "meta": dict(self.meta),
        }


# ---------------------------------------------------------------------- lookup
def bundled() -> dict[str, Path]:
    """Bundled scenario names -> files."""
    root = resources.files("scenarios")
    return {
        Path(entry.name).stem: Path(str(entry))
        for entry in root.iterdir()
        if entry.name.endswith(".toml")
    }


def search_path() -> list[Path]:
    """Directories named by ``COCREATE_SCENARIO_PATH``."""
    value = os.environ.get(ENV_PATH_VAR, "")
    return [Path(p) for p in value.split(os.pathsep) if p]


def available() -> dict[str, Path]:
    """Every scenario name -> file; the search path shadows bundled names."""
    found = bundled()
    for directory in reversed(search_path()):
        if directory.is_dir():
            found.update({p.stem: p for p in sorted(directory.glob("*.toml"))})
    return dict(sorted(found.items()))


def find(name_or_path: str | os.PathLike[str]) -> Path:
    """The file of a scenario given by path or name.

    Raises:
        ScenarioError: Not found (with the nearest names).
    """
    text = str(name_or_path)
    path = Path(text)
    if path.suffix == ".toml" or os.sep in text:
        if not path.is_file():
            raise ScenarioError(text, "", "no such scenario file")
        return path
    for directory in search_path():
        candidate = directory / f"{text}.toml"
        if candidate.is_file():
            return candidate
    known = bundled()
    if text in known:
        return known[text]
    near = difflib.get_close_matches(text, list(available()), n=3)
    hint = f"; did you mean {', '.join(map(repr, near))}?" if near else ""
    raise ScenarioError(text, "", f"unknown scenario{hint} (see `cocreate scenarios`)")


def load(name_or_path: str | os.PathLike[str]) -> Scenario:
    """Find, read and validate a scenario.

    Raises:
        ScenarioError: Not found, not TOML, or invalid (file, key and reason).
    """
    path = find(name_or_path)
    try:
        data = tomllib.loads(path.read_text(encoding="utf-8"))
    except tomllib.TOMLDecodeError as exc:
        raise ScenarioError(str(path), "", f"not valid TOML: {exc}") from None
    except UnicodeDecodeError as exc:
        raise ScenarioError(str(path), "", f"not UTF-8 text: {exc}") from None
    return parse(data, source=str(path), scenario_id=path.stem)


# ---------------------------------------------------------------------- validation
def _unknown(source: str, prefix: str, keys: Any, valid: set[str]) -> None:
    for key in keys:
        if key not in valid:
            near = difflib.get_close_matches(key, sorted(valid), n=1)
            hint = f"; did you mean {near[0]!r}?" if near else ""
            valid_list = ", ".join(sorted(valid))
            raise ScenarioError(source, prefix + key, f"unknown key{hint} (valid: {valid_list})")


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
    from cocreate_ma.world_config import WorldConfig

    env_keys = {"ball_start", "posture_jitter"}
    world_keys = {f.name for f in dataclasses.fields(WorldConfig)}
    _unknown(source, "env.", table, env_keys | world_keys)
    out: dict[str, Any] = {}
    if "ball_start" in table:
        value = table["ball_start"]
        if value not in BALL_STARTS:
            raise ScenarioError(
                source, "env.ball_start", f"{value!r} is not one of {', '.join(BALL_STARTS)}"
            )
        out["ball_start"] = value
    if "posture_jitter" in table:
        out["posture_jitter"] = _number(
            source, "env.posture_jitter", table["posture_jitter"], 0.0, 0.2, False
        )
    world = _typed_fields(
        source, "env.", {k: table[k] for k in table if k in world_keys}, WorldConfig
    )
    try:
        WorldConfig(**world)
    except ValueError as exc:
        bad = next((k for k in world if k in str(exc)), "")
        raise ScenarioError(source, f"env.{bad}" if bad else "env", str(exc)) from None
    return {**out, **world}


def _events(source: str, table: Mapping[str, Any]) -> dict[str, Any]:
    _unknown(source, "events.", table, {f.name for f in dataclasses.fields(EventConfig)})
    out = _typed_fields(source, "events.", table, EventConfig)
    for key, value in out.items():
        if key != "turn_cos" and value < 0:
            raise ScenarioError(source, f"events.{key}", f"must not be negative, got {value!r}")
    return out


def _seat(source: str, name: str, value: Any) -> SeatSpec:
    prefix = f"seats.{name}"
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
    return SeatSpec(player, MappingProxyType(dict(params)))


def parse(data: Mapping[str, Any], source: str, scenario_id: str) -> Scenario:
    """Validate parsed TOML data into a :class:`Scenario`.

    Raises:
        ScenarioError: The first problem found (file, key, reason).
    """
    _unknown(source, "", data, TOP_KEYS)
    if "description" not in data:
        raise ScenarioError(source, "description", "missing: say in one line what this is")
    description = data["description"]
    if not isinstance(description, str):
        raise ScenarioError(
            source, "description", f"must be a string, got {type(description).__name__}"
        )
    if not description.strip():
        raise ScenarioError(source, "description", "empty: say in one line what this is")
    if "duration_s" not in data:
        raise ScenarioError(source, "duration_s", "missing: how many simulated seconds")
    duration = _number(source, "duration_s", data["duration_s"], 1e-3, 86_400.0, False)
    seed = _number(source, "seed", data.get("seed", 0), 0, 2**63 - 1, True)
    env = _env(source, _table(source, "env", data.get("env", {})))
    control_hz = env.get("control_hz", 20)
    if duration * control_hz < 0.5:
        raise ScenarioError(
            source, "duration_s", f"{duration!r} is shorter than one control step (1/{control_hz})"
        )
    events = _events(source, _table(source, "events", data.get("events", {})))
    seats_table = _table(source, "seats", data.get("seats", {}))
    _unknown(source, "seats.", seats_table, set(SEATS))
    for name in SEATS:
        if name not in seats_table:
            raise ScenarioError(source, f"seats.{name}", "missing: both seats must be filled")
    seats = (
        _seat(source, SEATS[0], seats_table[SEATS[0]]),
        _seat(source, SEATS[1], seats_table[SEATS[1]]),
    )
    meta = _table(source, "meta", data.get("meta", {}))
    return Scenario(
        id=scenario_id,
        source=source,
        description=description.strip(),
        duration_s=duration,
        seed=seed,
        env=MappingProxyType(env),
        events=MappingProxyType(events),
        seats=seats,
        meta=MappingProxyType(dict(meta)),
    )

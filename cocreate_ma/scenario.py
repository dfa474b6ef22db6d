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
names the nearest valid one. :func:`load` checks the whole file and reports
every problem it finds (``ScenarioError.errors``), not just the first. Numbers
must be finite (TOML's ``nan`` and ``inf`` are refused everywhere) and within
each key's range, and tables and arrays nest at most :data:`MAX_DEPTH` deep.

**A scenario that names a module is code.** ``player = "module:attr"``
imports that module when the file is loaded (also by ``cocreate validate``),
and importing runs the module's code. Share and open such files as you would
a Python script. What the name points to must be a Player class or a
function marked with :func:`cocreate_ma.roster.player_factory`; anything
else is refused before it is called, and validating a file never calls a
factory. Files that use only bundled aliases import no code but this
package's own. A scenario is found by path, by name in the
directories of ``COCREATE_SCENARIO_PATH`` (``os.pathsep``-separated), or by
name among the bundled ones (package ``scenarios``). The file stem is the id.
"""

from __future__ import annotations

import dataclasses
import difflib
import inspect
import math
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
MAX_DEPTH = 16
MAX_DURATION_S = 86_400.0
MAX_SEED = 2**63 - 1
#: Physics steps per control step at most: beyond it one step takes seconds.
MAX_SUBSTEPS = 500

#: Ranges of the world's numbers (inclusive) beyond WorldConfig's own checks:
#: far outside them the physics is meaningless or a step takes forever.
WORLD_RANGES: dict[str, tuple[float, float]] = {
    "physics_hz": (1, 10_000),
    "control_hz": (1, 1_000),
    "seat_distance_m": (0.1, 10.0),
    "reach_min_m": (0.0, 10.0),
    "reach_max_m": (0.0, 20.0),
    "height_max_m": (0.0, 10.0),
    "hand_radius_m": (0.0, 1.0),
    "ball_radius_m": (0.0, 1.0),
    "ball_mass_kg": (0.0, 100.0),
    "hand_speed_limit_per_s": (0.0, 100.0),
    "hand_tau_s": (0.0, 10.0),
    "grasp_rate_per_s": (0.0, 100.0),
    "touch_margin_m": (0.0, 1.0),
    "restitution": (0.0, 1.0),
    "lateral_friction": (0.0, 10.0),
    "rolling_friction": (0.0, 10.0),
    "floor_slope_deg": (0.0, 20.0),
    "gravity_m_s2": (0.0, 100.0),
    "solver_iterations": (1, 1_000),
}


class ScenarioError(ValueError):
    """A scenario that cannot be found or is malformed.

    Args:
        source: The file (or name) the error is about.
        key: The dotted key, or "" for the file as a whole.
        reason: What is wrong.

    Attributes:
        errors: Every problem found in the file, this one first (one line each).
    """

    def __init__(self, source: str, key: str, reason: str) -> None:
        self.source, self.key, self.reason = source, key, reason
        self.errors: list[ScenarioError] = [self]
        super().__init__(self.line)

    def __reduce__(self) -> tuple[Any, ...]:
        # Rebuilt from its parts, so it crosses process boundaries (sweeps).
        return (ScenarioError, (self.source, self.key, self.reason))

    @property
    def line(self) -> str:
        """This error alone, in one line: file, key, reason."""
        where = f"{self.source}: {self.key}: " if self.key else f"{self.source}: "
        return _printable(where + self.reason)

    @classmethod
    def of(cls, errors: list[ScenarioError]) -> ScenarioError:
        """One error standing for all of ``errors`` (the first, with a count of the rest)."""
        first = errors[0]
        combined = cls(first.source, first.key, first.reason)
        combined.errors = list(errors)
        if len(errors) > 1:
            more = f" (and {len(errors) - 1} more; `cocreate validate` lists them)"
            combined.args = (first.line + more,)
        return combined


def _printable(text: str) -> str:
    """``text`` with control characters escaped, so an error stays one line.

    Keys and values come from the file, and a key may hold a newline.
    """
    return "".join(c if c.isprintable() else repr(c)[1:-1] for c in text)


@dataclass(frozen=True)
class SeatSpec:
    """Who sits in a seat: a player name and its keyword parameters.

    Attributes:
        player: The player's name (see :mod:`cocreate_ma.roster`).
        params: Its keyword parameters.
        source: The scenario file, for messages.
        key: The seat's key in the file (``"seats.seat_0"``), for messages.
    """

    player: str
    params: Mapping[str, Any] = field(default_factory=lambda: MappingProxyType({}))
    source: str = field(default="", compare=False)
    key: str = field(default="", compare=False)

    def build(self) -> Player:
        """Build the player.

        Raises:
            ScenarioError: The player rejected its parameters, naming the file
                and the seat's key.
        """
        try:
            return roster.build(self.player, dict(self.params))
        except roster.PlayerError as exc:
            raise ScenarioError(self.source or "scenario", f"{self.key}.params", str(exc)) from exc

    def check(self) -> bool:
        """Build the player if that calls no factory; False if it was not built.

        A Player class is built, so its checks of parameter values run; a
        factory (even a marked one) is never called just to check a file.

        Raises:
            ScenarioError: As :meth:`build`.
        """
        if not inspect.isclass(roster.resolve(self.player)):
            return False
        self.build()
        return True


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
    except RecursionError:
        raise ScenarioError(
            str(path), "", f"not readable: nested too deeply (at most {MAX_DEPTH} levels)"
        ) from None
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
    """The env table; every key is checked, and all its errors are raised together."""
    from cocreate_ma.world_config import WorldConfig

    errors: list[ScenarioError] = []

    def attempt(check: Any, *args: Any) -> Any:
        try:
            return check(*args)
        except ScenarioError as exc:
            errors.extend(exc.errors)
            return None

    env_keys = {"ball_start", "posture_jitter"}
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
        config = WorldConfig(**world)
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


def parse(data: Mapping[str, Any], source: str, scenario_id: str) -> Scenario:
    """Validate parsed TOML data into a :class:`Scenario`.

    Every section is checked even after one fails, so the error lists every
    problem at once.

    Raises:
        ScenarioError: The first problem found (file, key, reason); its
            ``errors`` holds all of them.
    """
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
            specs.append(_seat(source, name, seats_table[name]))
        except ScenarioError as exc:
            errors.append(exc)
    return errors if errors else (specs[0], specs[1])

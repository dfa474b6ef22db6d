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
function marked with :func:`cocreate_ma.players.registry.player_factory`; anything
else is refused before it is called, and validating a file never calls a
factory. Files that use only bundled aliases import no code but this
package's own. A scenario is found by path, by name in the
directories of ``COCREATE_SCENARIO_PATH`` (``os.pathsep``-separated), or by
name among the bundled ones (package ``scenarios``). The file stem is the id.

The checks themselves are in :mod:`cocreate_ma.scenario.checks`; finding and
reading a file in :mod:`cocreate_ma.scenario.files`.
"""

from __future__ import annotations

import inspect
from collections.abc import Mapping
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import TYPE_CHECKING, Any

from cocreate_ma.players import registry as roster
from cocreate_ma.players.contracts import Player
from cocreate_ma.world.events import EventConfig

if TYPE_CHECKING:
    from cocreate_ma.environment.parallel import CoCreationEnv

ENV_PATH_VAR = "COCREATE_SCENARIO_PATH"
SEATS = ("seat_0", "seat_1")
BALL_STARTS = ("seat_0", "seat_1", "middle", "random")
TOP_KEYS = {"description", "duration_s", "seed", "env", "events", "seats", "meta"}
SEAT_KEYS = {"player", "params"}
MAX_DEPTH = 16
MAX_DURATION_S = 86_400.0
MAX_SEED = 2**63 - 1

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
    "floor_touch_margin_m": (0.0, 1.0),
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
        player: The player's name (see :mod:`cocreate_ma.players.registry`).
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
        from cocreate_ma.environment.parallel import CoCreationEnv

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

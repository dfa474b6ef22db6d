"""What one session of a study yields: a typed, JSON-ready :class:`SessionResult`.

A worker returns a :class:`SessionResult`, or a :class:`SessionFailure` when
the session raised; ``results.jsonl`` holds :meth:`SessionResult.as_dict`
and reads it back with :meth:`SessionResult.from_dict`, so a result is the
same whether it ran here, on a pool or on a Dask worker, or was read back
from disk.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

__all__ = ["GameOutcome", "SessionFailure", "SessionResult"]


@dataclass(frozen=True)
class GameOutcome:
    """One game in one session.

    Attributes:
        reciprocated: Its cycle was repeated at least twice in a row.
        max_cycles: The longest run, in cycles (0: never begun).
        reciprocated_runs: How many runs were reciprocated.
        second_vs_first: For the first reciprocated run with the agent's
            values: cycle 2 minus cycle 1 of each (``ruled_<rule>_diff``,
            ``pred_error_<rule>_diff``, ...); None without one.
    """

    reciprocated: bool
    max_cycles: int = 0
    reciprocated_runs: int = 0
    second_vs_first: Mapping[str, float | None] | None = None

    def change(self, prefix: str) -> float | None:
        """The cycle-2-minus-cycle-1 change of ``prefix`` summed over the rule types, if any."""
        if not self.reciprocated or not self.second_vs_first:
            return None
        values = [
            v for k, v in self.second_vs_first.items() if k.startswith(prefix) and v is not None
        ]
        return sum(values) if values else None


@dataclass(frozen=True)
class SessionResult:
    """The summary of one finished session.

    Attributes:
        label: The study cell it belongs to.
        scenario: The scenario's id.
        seed: The session's seed.
        seats: Per seat, the player's name.
        seat_params: Per seat, the player's parameters.
        sim_s: Simulated seconds.
        games: Game -> its outcome, for every detector of the session.
        games_shifted: Game -> reciprocated in the session's time-shift
            surrogate (the chance baseline); None for a session too short to shift.
        new_candidates: Recurring motifs no named game matches.
        longest_run: The reciprocated run with the most cycles: ``{"game",
            "cycles": [[start_s, end_s], ...]}``, or None.
        actions: Per seat, what it chose (``distinct``, ``entropy_bits``,
            ``decisions``, ``entropy_bits_per_window``, ``distinct_by_s``).
        diagnose: The session's co-creation funnel
            (:func:`cocreate_ma.analysis.diagnose.diagnose`).
        skipped: Detector plugins that failed on this session, one line each.
    """

    label: str
    scenario: str
    seed: int
    seats: tuple[str, ...]
    seat_params: tuple[Mapping[str, Any], ...]
    sim_s: float
    games: Mapping[str, GameOutcome]
    games_shifted: Mapping[str, bool] | None
    new_candidates: int = 0
    longest_run: Mapping[str, Any] | None = None
    actions: tuple[Mapping[str, Any], ...] = ()
    diagnose: Mapping[str, Any] = field(default_factory=dict)
    skipped: tuple[str, ...] = ()

    def reciprocated(self, game: str = "any") -> bool:
        """Whether ``game`` (or, for ``"any"``, some game) was reciprocated."""
        if game == "any":
            return any(g.reciprocated for g in self.games.values())
        outcome = self.games.get(game)
        return outcome is not None and outcome.reciprocated

    def shifted(self, game: str = "any") -> bool | None:
        """The same in the time-shift surrogate; None for a session too short to shift."""
        if self.games_shifted is None:
            return None
        if game == "any":
            return any(self.games_shifted.values())
        return bool(self.games_shifted.get(game, False))

    def max_cycles(self) -> int:
        """The longest run of any game, in cycles."""
        return max((g.max_cycles for g in self.games.values()), default=0)

    def as_dict(self) -> dict[str, Any]:
        """Plain JSON-ready data (one line of ``results.jsonl``)."""
        out = dataclasses.asdict(self)
        out["seats"] = list(self.seats)
        out["seat_params"] = [dict(p) for p in self.seat_params]
        out["actions"] = [dict(a) for a in self.actions]
        if not self.skipped:
            del out["skipped"]
        else:
            out["skipped"] = list(self.skipped)
        return out

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> SessionResult:
        """The result :meth:`as_dict` wrote."""
        fields = {f.name for f in dataclasses.fields(cls)}
        values = {k: v for k, v in data.items() if k in fields}
        values["games"] = {g: GameOutcome(**v) for g, v in data["games"].items()}
        values["seats"] = tuple(data["seats"])
        values["seat_params"] = tuple(data["seat_params"])
        values["actions"] = tuple(data.get("actions", ()))
        values["skipped"] = tuple(data.get("skipped", ()))
        return cls(**values)


@dataclass(frozen=True)
class SessionFailure:
    """A session that raised, or whose worker process died.

    Attributes:
        error: ``"<ExceptionType>: <message>"``, one line.
        traceback: The formatted traceback ("" when the worker died).
    """

    error: str
    traceback: str = ""

"""What every detector shares: the detection record and views of a trajectory.

Detectors are pure functions of a :class:`~cocreate_ma.record.trajectory.Trajectory`
(its event stream and its state columns); they never run physics. This module
turns a trajectory into the few things the games are made of:

- **transfers**: the ball leaving one seat's hand and arriving in a hand,
  with what happened in between (did it touch the floor, cross the middle);
- **arm moves**: each seat's arm going *out* (reach above ``out_reach``) or
  *in* (below ``in_reach``), with hysteresis so a wobble is not a move.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from cocreate_ma.record.trajectory import Trajectory
from cocreate_ma.world.events import Event
from cocreate_ma.world.observation import EXTENDED_REACH, RETRACTED_REACH

#: Prefixes of the co-creation agent's Decision.info keys that detections
#: report per cycle (``ruled_partner``, ``pred_error_ball``, ...).
AGENT_KEYS = ("ruled", "pred_error")


@dataclass(frozen=True)
class Cycle:
    """One cycle of a game.

    Attributes:
        start_s: When the cycle began.
        end_s: When it was complete.
        agent: Per seat with a co-creation agent, the mean over the cycle's
            rows of each info column whose name starts with one of
            :data:`AGENT_KEYS` (its ruled and prediction error per rule type).
    """

    start_s: float
    end_s: float
    agent: dict[str, dict[str, float]] = field(default_factory=dict)


@dataclass(frozen=True)
class Detection:
    """A run of consecutive cycles of one game.

    Attributes:
        game: The detector's name.
        seats: The seats taking part (always both: 0 and 1).
        initiator: The seat whose move opened the first cycle.
        cycles: The cycles, in order.
    """

    game: str
    seats: tuple[int, ...]
    initiator: int
    cycles: tuple[Cycle, ...]

    @property
    def start_s(self) -> float:
        """Start of the first cycle."""
        return self.cycles[0].start_s

    @property
    def end_s(self) -> float:
        """End of the last cycle."""
        return self.cycles[-1].end_s

    @property
    def n_cycles(self) -> int:
        """Number of cycles."""
        return len(self.cycles)

    @property
    def reciprocated(self) -> bool:
        """The cycle repeated at least twice in a row."""
        return self.n_cycles >= 2

    def as_dict(self) -> dict[str, Any]:
        """Plain data (for JSON)."""
        return {
            "game": self.game,
            "seats": list(self.seats),
            "initiator": self.initiator,
            "start_s": self.start_s,
            "end_s": self.end_s,
            "cycles": self.n_cycles,
            "reciprocated": self.reciprocated,
            "per_cycle": [
                {"start_s": c.start_s, "end_s": c.end_s, "agent": c.agent} for c in self.cycles
            ],
        }


@dataclass(frozen=True)
class Transfer:
    """The ball leaving ``giver``'s hand until some hand holds it again.

    Attributes:
        giver: Seat that released the ball.
        taker: Seat that grasped it next (may equal ``giver``), or -1 if none did.
        release: The release event.
        grasp: The next grasp event, or None.
        landed: A ``land`` event happened in between (it touched the floor
            after being in the air).
        first_land: The first such land event, or None.
        crossed: ``cross`` events in between (the ball passed the middle free).
    """

    giver: int
    taker: int
    release: Event
    grasp: Event | None
    landed: bool
    first_land: Event | None
    crossed: tuple[Event, ...]

    @property
    def duration_s(self) -> float:
        """Release to grasp (inf if never grasped)."""
        return math.inf if self.grasp is None else self.grasp.t_s - self.release.t_s


def transfers(events: Sequence[Event]) -> list[Transfer]:
    """Every release with what followed until the next grasp."""
    out: list[Transfer] = []
    open_release: Event | None = None
    lands: list[Event] = []
    crosses: list[Event] = []
    for e in events:
        if e.kind == "release" and e.seat is not None:
            open_release, lands, crosses = e, [], []
        elif open_release is not None and e.kind == "land":
            lands.append(e)
        elif open_release is not None and e.kind == "cross":
            crosses.append(e)
        elif open_release is not None and e.kind == "grasp" and e.seat is not None:
            out.append(_transfer(open_release, e, lands, crosses))
            open_release = None
    if open_release is not None:
        out.append(_transfer(open_release, None, lands, crosses))
    return out


def _transfer(
    release: Event, grasp: Event | None, lands: list[Event], crosses: list[Event]
) -> Transfer:
    assert release.seat is not None
    taker = -1 if grasp is None or grasp.seat is None else grasp.seat
    return Transfer(
        release.seat,
        taker,
        release,
        grasp,
        bool(lands),
        lands[0] if lands else None,
        tuple(crosses),
    )


@dataclass(frozen=True)
class ArmMove:
    """A seat's arm going out (``out=True``) or in, at time ``t_s``."""

    seat: int
    out: bool
    t_s: float


def next_move(moves: Sequence[ArmMove], seat: int, after_s: float) -> ArmMove | None:
    """The first arm move of ``seat`` strictly after ``after_s``.

    Strictly later: a tie has no leader, so the seats are treated alike.
    """
    return next((m for m in moves if m.seat == seat and m.t_s > after_s), None)


class Series:
    """The state columns detectors use, as numpy arrays.

    Args:
        trajectory: The recorded session.
    """

    def __init__(self, trajectory: Trajectory) -> None:
        self.trajectory = trajectory
        self.t_s = trajectory.column("t_s")
        self.reach = np.stack([trajectory.column(f"seat{s}_reach") for s in (0, 1)])
        self.holder = trajectory.column("holder")
        self.on_floor = trajectory.column("ball_on_floor").astype(bool)
        self.events = trajectory.events
        self.agent_columns: dict[int, dict[str, np.ndarray]] = {}
        for s in (0, 1):
            prefix = f"seat{s}_"
            columns = {
                name[len(prefix) :]: trajectory.column(name)
                for name in trajectory.table.column_names
                if name.startswith(prefix) and name[len(prefix) :].startswith(AGENT_KEYS)
            }
            if columns:
                self.agent_columns[s] = columns

    def arm_moves(
        self, out_reach: float = EXTENDED_REACH, in_reach: float = RETRACTED_REACH
    ) -> list[ArmMove]:
        """Each seat's arm going out / in, in time order (hysteresis between thresholds)."""
        moves: list[ArmMove] = []
        for seat in (0, 1):
            state: bool | None = None
            for t, r in zip(self.t_s, self.reach[seat], strict=True):
                if r > out_reach and state is not True:
                    if state is not None:
                        moves.append(ArmMove(seat, True, float(t)))
                    state = True
                elif r < in_reach and state is not False:
                    if state is not None:
                        moves.append(ArmMove(seat, False, float(t)))
                    state = False
        return sorted(moves, key=lambda m: (m.t_s, m.seat))

    def free_on_floor(self, start_s: float, end_s: float) -> bool:
        """Whether the ball lay or rolled on the floor, free, at some row in (start_s, end_s)."""
        rows = (self.t_s > start_s) & (self.t_s < end_s)
        return bool(np.any(self.on_floor[rows] & (self.holder[rows] < 0)))

    def held_throughout(self, seat: int, start_s: float, end_s: float) -> bool:
        """Whether ``seat`` held the ball at every row in [start_s, end_s]."""
        rows = (self.t_s >= start_s) & (self.t_s <= end_s)
        return bool(np.all(self.holder[rows] == seat))

    def cycle(self, start_s: float, end_s: float) -> Cycle:
        """A cycle with the agents' mean ruled / prediction error inside it."""
        rows = (self.t_s >= start_s) & (self.t_s <= end_s)
        agent: dict[str, dict[str, float]] = {}
        for seat, columns in self.agent_columns.items():
            values = {}
            for key, column in columns.items():
                inside = column[rows]
                inside = inside[~np.isnan(inside)]
                values[key] = float(inside.mean()) if inside.size else math.nan
            agent[f"seat_{seat}"] = values
        return Cycle(float(start_s), float(end_s), agent)


#: One part of a cycle: (seat whose move opens it, start_s, end_s); None breaks a run.
Unit = tuple[int, float, float] | None


def runs(
    game: str,
    series: Series,
    units: Sequence[Unit],
    per_cycle: int,
    max_gap_s: float,
) -> list[Detection]:
    """Group consecutive game units into cycles and runs.

    A *unit* is one half (``per_cycle`` == 2) or the whole (``per_cycle`` ==
    1) of a cycle. Units must alternate seats (halves) or keep the initiator
    (wholes), and each must begin within ``max_gap_s`` of the end of the one
    before; ``None`` (something else happened in between) ends a run. A run
    is cut into cycles of ``per_cycle`` units, dropping a trailing incomplete
    one.
    """
    detections: list[Detection] = []
    current: list[tuple[int, float, float]] = []

    def close() -> None:
        n = len(current) // per_cycle
        if n:
            cycles = tuple(
                series.cycle(current[i * per_cycle][1], current[i * per_cycle + per_cycle - 1][2])
                for i in range(n)
            )
            detections.append(Detection(game, (0, 1), current[0][0], cycles))

    for unit in units:
        if unit is None:
            close()
            current = []
            continue
        if current:
            prev = current[-1]
            expected = 1 - prev[0] if per_cycle == 2 else current[0][0]
            if unit[0] != expected or unit[1] - prev[2] > max_gap_s:
                close()
                current = []
        current.append(unit)
    close()
    return detections

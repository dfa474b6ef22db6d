"""Where co-creation stops: the paper's four phases as a funnel over a record.

:func:`diagnose` reads one :class:`~cocreate_ma.record.trajectory.Trajectory` and
returns plain numbers; :func:`aggregate` sums and medians them over sessions.
Every count is per *proposer* seat ``A``; ``B`` is the other seat.

The ball in play (free and dead stretches, where the dead ball lay,
possession) is :mod:`cocreate_ma.analysis.ball_play`'s.

1. **Various actions** (seats that report ``action_index``; decisions are the
   rows with ``decided`` == 1, or each change of index): decisions, distinct
   actions, entropy of their frequencies (bits), decisions that repeat the one
   before.
2. **Interpretable actions** of A, each with A's context (A's reach and
   height, B's reach):

   - ``offer``: A carries the ball to where B's hand could take it (a ball A
     took there is no offer until it has left; offers less than
     ``gesture_s`` apart are one);
   - ``extend``: A's arm goes out (reach above ``out_reach``, back in below
     ``in_reach``, as the detectors see it) while A holds the ball (an offer
     is usually an extension too);
   - ``drop``: A releases the ball higher than ``low_m`` and it first lands on
     A's half;
   - ``roll``: A releases it at most ``low_m`` high and it rolls on the floor.

   B's *response* within ``response_window_s``, the strongest of: ``take``
   (B grasps the ball above ``low_m``), ``pick_up`` (B grasps it from lower),
   ``reach`` (B's hand moves ``approach_m`` and ends that much closer to the
   ball), ``move``
   (B's arm starts extending or retracting). ``responded`` counts the first
   three; an arm that moves anyway is no answer.
3. **Repeats**: an interpretable action of the kind of A's previous one of
   that kind, within ``repeat_window_s`` of it and in a similar context (each
   context number within ``context_tol``). ``repeats_after_response``: the
   previous one drew a response; ``confirmed``: and this one drew a response
   of the same type. For an agent seat, ``agent_repeats_after_response``:
   responded actions after which the agent chose the action it was carrying
   out again within ``repeat_window_s``. Reciprocations are the detectors'
   reciprocated runs (:mod:`cocreate_ma.games`).
4. **Change after habituation**: ``changes_after_confirmed``: A's next
   interpretable action after a confirmed repeat (and ``gesture_s`` after it,
   so an extension that goes with an offer is not a change) is of another
   kind. For an
   agent seat (``habit_*`` columns), ``habit_rises``: decisions whose action
   the agent had chosen before and whose habit there (summed over the rule
   types) is higher now; ``changes_after_habituation``: such decisions
   followed by a decision for a different action.
"""

from __future__ import annotations

import math
import statistics
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from cocreate_ma.analysis.ball_play import (
    DEAD_AFTER_S,
    X_EDGES_M,
    ball_play,
    reachable,
    recorded_world,
    weighted_quantiles,
)
from cocreate_ma.games.base import Series, transfers
from cocreate_ma.record.measures import action_entropy, decisions
from cocreate_ma.record.trajectory import Trajectory
from cocreate_ma.world.observation import EXTENDED_REACH, RETRACTED_REACH

KINDS = ("offer", "extend", "drop", "roll")
RESPONSES = ("take", "pick_up", "reach", "move")


@dataclass(frozen=True)
class DiagnoseConfig:
    """Thresholds of the diagnostic (their use: the module docstring).

    Attributes:
        dead_after_s: Seconds of a free stretch that are still in play.
        response_window_s: How long after an action a response may come.
        repeat_window_s: How long after an action its repeat may come.
        context_tol: Largest difference of each context number in a repeat.
        low_m: Ball height (world z) at or below which a release or grasp is low.
        out_reach: Reach above which an arm is out.
        in_reach: Reach below which it is in again.
        approach_m: How far a reaching hand moves and comes closer to the ball.
        gesture_s: Actions of one seat less than this apart are one gesture.
    """

    dead_after_s: float = DEAD_AFTER_S
    response_window_s: float = 3.0
    repeat_window_s: float = 15.0
    context_tol: float = 0.25
    low_m: float = 0.25
    out_reach: float = EXTENDED_REACH
    in_reach: float = RETRACTED_REACH
    approach_m: float = 0.1
    gesture_s: float = 0.5


@dataclass(frozen=True)
class Action:
    """One interpretable action of ``seat`` and the other seat's response (or None)."""

    seat: int
    kind: str
    t_s: float
    context: tuple[float, float, float]
    response: str | None


def _phase1(actions: np.ndarray) -> dict[str, Any]:
    if not actions.size:
        return {
            "decisions": 0,
            **dict.fromkeys(("distinct_actions", "entropy_bits", "repeat_previous")),
        }
    return {
        "decisions": int(actions.size),
        "distinct_actions": int(np.unique(actions).size),
        "entropy_bits": action_entropy(actions),
        "repeat_previous": int(np.sum(actions[1:] == actions[:-1])),
    }


def interpretable_actions(
    trajectory: Trajectory, config: DiagnoseConfig | None = None
) -> list[Action]:
    """Every interpretable action of both seats with the response, in time order."""
    c = config or DiagnoseConfig()
    series = Series(trajectory)
    t, holder, reach = series.t_s, series.holder, series.reach
    col = trajectory.column
    height = np.stack([col(f"seat{s}_height") for s in (0, 1)])
    bx, bz = col("ball_x_m"), col("ball_z_m")
    hand = np.stack([np.stack([col(f"seat{s}_x_m"), col(f"seat{s}_z_m")]) for s in (0, 1)])
    dist = np.hypot(hand[:, 0] - bx, hand[:, 1] - bz)
    world = recorded_world(trajectory)

    def row(time: float) -> int:
        return min(int(np.searchsorted(t, time - 1e-9)), len(t) - 1)

    found: list[tuple[int, str, int]] = []  # (seat, kind, row)
    for a in (0, 1):
        offering = (holder == a) & reachable(bx, bz, 1 - a, world)
        last_end = -math.inf
        carried = np.r_[False, (holder[:-1] == a) & ~offering[:-1]]  # not just taken there
        for i in np.flatnonzero(offering & carried):
            if t[i] - last_end >= c.gesture_s:
                found.append((a, "offer", int(i)))
            rest = np.flatnonzero(~offering[i:])
            last_end = t[i + rest[0]] if rest.size else math.inf
    for m in series.arm_moves(c.out_reach, c.in_reach):
        if m.out and holder[row(m.t_s)] == m.seat:
            found.append((m.seat, "extend", row(m.t_s)))
    for tr in transfers(series.events):
        end = tr.grasp.t_s if tr.grasp is not None else math.inf
        rolled = any(
            e.kind == "roll_start" and tr.release.t_s <= e.t_s <= end for e in series.events
        )
        land = tr.first_land
        own = land is not None and (land.x_m < 0) == (tr.giver == 0)
        if tr.release.z_m <= c.low_m and rolled:
            found.append((tr.giver, "roll", row(tr.release.t_s)))
        elif tr.release.z_m > c.low_m and own:
            found.append((tr.giver, "drop", row(tr.release.t_s)))

    grasps = [(e.t_s, e.seat, e.z_m) for e in series.events if e.kind == "grasp"]
    moves = [(e.t_s, e.seat) for e in series.events if e.kind in ("extend_start", "retract_start")]

    def response(a: int, i: int) -> str | None:
        b, t0, t1 = 1 - a, t[i], t[i] + c.response_window_s
        for tg, seat, zg in grasps:
            if seat == b and t0 < tg <= t1:
                return "take" if zg > c.low_m else "pick_up"
        window = (t > t0) & (t <= t1)
        closer = dist[b][window] <= dist[b][i] - c.approach_m
        moved = np.hypot(*(hand[b][:, window] - hand[b][:, i : i + 1])) >= c.approach_m
        if np.any(closer & moved):
            return "reach"
        return "move" if any(s == b and t0 < tm <= t1 for tm, s in moves) else None

    out = [
        Action(a, kind, float(t[i]), (reach[a, i], height[a, i], reach[1 - a, i]), response(a, i))
        for a, kind, i in found
    ]
    return sorted(out, key=lambda x: (x.t_s, x.seat, KINDS.index(x.kind)))


def _responded(action: Action) -> bool:
    return action.response in ("take", "pick_up", "reach")


def _phases23(
    own: Sequence[Action], c: DiagnoseConfig, t_s: np.ndarray, rows: np.ndarray, idx: np.ndarray
) -> dict[str, Any]:
    repeats = after = confirmed = changes = 0
    previous: dict[str, Action] = {}
    pending, own_kind, pending_s = False, "", 0.0  # a confirmed repeat awaiting A's next
    for x in own:
        if pending and x.t_s - pending_s >= c.gesture_s:  # after the confirmed gesture
            changes += x.kind != own_kind
            pending = False
        p = previous.get(x.kind)
        if (
            p is not None
            and x.t_s - p.t_s <= c.repeat_window_s
            and max(abs(u - v) for u, v in zip(x.context, p.context, strict=True)) <= c.context_tol
        ):
            repeats += 1
            if _responded(p):
                after += 1
                if x.response == p.response:
                    confirmed += 1
                    pending, own_kind, pending_s = True, x.kind, x.t_s
        previous[x.kind] = x
    agent = None
    if idx.size:
        times = t_s[rows]
        agent = 0
        for x in filter(_responded, own):
            k = int(np.searchsorted(times, x.t_s + 1e-9)) - 1  # the decision in force
            later = (times > x.t_s) & (times <= x.t_s + c.repeat_window_s)
            agent += int(k >= 0 and bool(np.any(idx[later] == idx[k])))
    return {
        "actions": {k: sum(x.kind == k for x in own) for k in KINDS},
        "interpretable": len(own),
        "responses": {r: sum(x.response == r for x in own) for r in RESPONSES},
        "responded": sum(map(_responded, own)),
        "repeats": repeats,
        "repeats_after_response": after,
        "confirmed": confirmed,
        "agent_repeats_after_response": agent,
        "changes_after_confirmed": changes,
    }


def _phase4(trajectory: Trajectory, seat: int, rows: np.ndarray, idx: np.ndarray) -> dict[str, Any]:
    prefix = f"seat{seat}_habit_"
    names = [n for n in trajectory.table.column_names if n.startswith(prefix)]
    if not names or not idx.size:
        return {"habit_rises": None, "changes_after_habituation": None}
    habit = np.nansum([trajectory.column(n)[rows] for n in names], axis=0)
    rises = changes = 0
    last: dict[int, float] = {}
    for j, a in enumerate(idx.tolist()):
        if a in last and habit[j] > last[a] + 1e-12:
            rises += 1
            changes += int(j + 1 < idx.size and idx[j + 1] != a)
        last[a] = float(habit[j])
    return {"habit_rises": rises, "changes_after_habituation": changes}


def diagnose(
    trajectory: Trajectory, catalogue: Any = None, config: DiagnoseConfig | None = None
) -> dict[str, Any]:
    """The funnel of one session, JSON-ready (see the module docstring).

    Args:
        trajectory: The recorded session.
        catalogue: Its :class:`~cocreate_ma.games.Catalogue`, if already detected.
        config: Thresholds.
    """
    from cocreate_ma import games

    c = config or DiagnoseConfig()
    catalogue = catalogue if catalogue is not None else games.detect(trajectory)
    acts = interpretable_actions(trajectory, c)
    t = trajectory.column("t_s")
    seats = []
    for s in (0, 1):
        rows, idx = decisions(trajectory, s)
        own = [x for x in acts if x.seat == s]
        seats.append(
            {**_phase1(idx), **_phases23(own, c, t, rows, idx), **_phase4(trajectory, s, rows, idx)}
        )
    recip = {
        g: sum(d.reciprocated for d in catalogue.detections if d.game == g) for g in games.names()
    }
    return {
        "ball": ball_play(trajectory, c.dead_after_s),
        "seats": seats,
        "reciprocated": {**recip, "any": int(any(recip.values()))},
    }


# ---------------------------------------------------------------- over sessions
def flatten(funnel: Mapping[str, Any], prefix: str = "") -> dict[str, float]:
    """The numbers of a funnel as ``{"dotted.key": value}`` (None left out)."""
    out: dict[str, float] = {}
    items = funnel.items() if isinstance(funnel, Mapping) else enumerate(funnel)
    for key, value in items:
        name = f"{prefix}{key}"
        if isinstance(value, Mapping | list | tuple):
            out.update(flatten(value, name + "."))  # type: ignore[arg-type]
        elif value is not None and not isinstance(value, str):
            out[name] = float(value)
    return out


def _weighted_mean(flat: Sequence[Mapping[str, float]], key: str, weight: str) -> float | None:
    """``key`` over the sessions that have it, weighted by each one's ``weight``."""
    pairs = [(f[key], f[weight]) for f in flat if key in f]
    total = sum(w for _, w in pairs)
    return sum(v * w for v, w in pairs) / total if total else None


def aggregate(funnels: Sequence[Mapping[str, Any]]) -> dict[str, Any]:
    """Sum, median and sessions with a positive value of every number, over sessions.

    The out-of-play x quantiles and reach shares are pooled: from the summed
    histogram (bin centres) and weighted by each session's out-of-play time.
    """
    flat = [flatten(f) for f in funnels]
    keys = list(dict.fromkeys(k for f in flat for k in f))
    agg: dict[str, Any] = {"n": len(flat), "sum": {}, "median": {}, "sessions_with": {}}
    for k in keys:
        values = [f[k] for f in flat if k in f]
        agg["sum"][k] = float(sum(values))
        agg["median"][k] = float(statistics.median(values))
        agg["sessions_with"][k] = sum(v > 0 for v in values)
    hist = np.array([agg["sum"].get(f"ball.dead_x_hist_s.{i}", 0.0) for i in range(20)])
    centres = (np.array(X_EDGES_M[:-1]) + np.array(X_EDGES_M[1:])) / 2
    pooled: dict[str, Any] = {"dead_x_m": weighted_quantiles(centres, hist)}
    out = agg["sum"].get("ball.out_of_play_s", 0.0)
    session = agg["sum"].get("ball.session_s", 0.0)
    pooled["out_of_play_fraction"] = out / session if session else None
    for name in (
        "dead_reachable.seat_0",
        "dead_reachable.seat_1",
        "dead_reachable.either",
        "dead_at_rest",
    ):
        pooled[name] = _weighted_mean(flat, f"ball.{name}", "ball.out_of_play_s")
    for seat in ("seat_0", "seat_1"):
        key = f"ball.possession.{seat}"
        held = agg["sum"].get(f"{key}.held_s", 0.0)
        pooled[f"possession.{seat}.held_fraction"] = held / session if session else None
        pooled[f"possession.{seat}.held_within_other_reach"] = _weighted_mean(
            flat, f"{key}.held_within_other_reach", f"{key}.held_s"
        )
    agg["pooled"] = pooled
    return agg

"""Complementary arms.

One cycle, A the initiator and B the partner: **A extends while B pulls back,
then A pulls back while B extends** (the paper's participant H: "the robot
extending its arms, the partner pulling back her arms, the robot pulling
back its arms, and the partner extending her arms"). The initiator A is the
seat that extends in the first half of the first cycle.

Each half of a cycle is a *complementary pair*: one arm going out (reach
above ``out_reach``) and the other seat's arm going in (below ``in_reach``),
either *together* (at most ``sync_s`` apart) or as a *lead and its
response* (the response at most ``max_lag_s`` after the lead). After the
pair the arms stay in that opposite configuration for at least
``min_dwell_s`` (until the next arm move). A half's *extender* is the seat
whose arm went out.

How pairs are read. The arm moves are grouped into *moments* (one move, or
one move of each seat at most ``sync_s`` apart) and read in time order. A
moment of two moves is a pair. A single move is a lead; its response is the
next moment if that is a single move of the other seat, at most
``max_lag_s`` later, with no grasp or release in between; a lead without one
is unpaired. A move belongs to at most one pair and the reading goes on
after it, so pairs are locked to where the exchange began (its first move,
or the first move after an unpaired one). Pairs whose moves go the same way
(both out, or both in) are no half: they are *mirroring*, as in a feint or
in one player copying the other (A out, B out, A in, B in). The onset is
what tells the two apart: as a cyclic sequence, "A out, B in, A in, B out"
(complementary, A leading) is the same as "B out, A out, B in, A in"
(mirroring, B leading).

A run. Halves alternate who extends, and each begins within ``max_gap_s``
of the end of the one before. A game repeats the *same* cycle at about the
same pace: each half has a *form*, who led it (A, B, or both together), and
every cycle of a run has the form of the first; the intervals between the
onsets of consecutive halves differ at most by a factor
``max_tempo_ratio``. A half that breaks the form or the pace ends the run,
and a new run begins with it (and with the half before it, if that one was
not yet part of a complete cycle). An unpaired move or a mirroring pair ends
the run, and so does a grasp or release: the ball plays no part (the
counter-moves of a hand-over or a pick-up are not this game), though one
seat may hold it throughout.

Moves that make a feint are the feint's (:mod:`~cocreate_ma.games.feint`):
a pair with a move inside a feint cycle is no half. With one seat holding
the ball, "A extends, B pulls back, A pulls back, B extends" is, from the
holder B's extension on, the very moves of a feint by B (B offers, A
reaches, B pulls back, A pulls back), and the ball is what gives them that
meaning.
"""

from __future__ import annotations

import itertools
from collections.abc import Sequence
from dataclasses import dataclass

from cocreate_ma.games import feint
from cocreate_ma.games.base import ArmMove, Detection, Series
from cocreate_ma.record.trajectory import Trajectory
from cocreate_ma.world.observation import EXTENDED_REACH, RETRACTED_REACH

NAME = "complementary"


@dataclass(frozen=True)
class Half:
    """One complementary pair.

    Attributes:
        extender: The seat whose arm went out.
        leader: The seat that moved first, or -1 when both moved together.
        start_s: The first move of the pair.
        end_s: The second move of the pair.
    """

    extender: int
    leader: int
    start_s: float
    end_s: float


def slots(moves: list[ArmMove], sync_s: float) -> list[list[ArmMove]]:
    """Arm moves grouped into moments: one move, or one of each seat together.

    Moves at the same time are one moment (so the seats are treated alike);
    a single move joins the single move of the other seat before it when it
    came at most ``sync_s`` later.
    """
    by_time: list[list[ArmMove]] = []
    for m in moves:
        if by_time and by_time[-1][0].t_s == m.t_s:
            by_time[-1].append(m)
        else:
            by_time.append([m])
    out: list[list[ArmMove]] = []
    for group in by_time:
        prev = out[-1] if out else None
        if (
            len(group) == 1
            and prev is not None
            and len(prev) == 1
            and prev[0].seat != group[0].seat
            and group[0].t_s - prev[0].t_s <= sync_s
        ):
            prev.append(group[0])
        else:
            out.append(list(group))
    return out


def halves(
    series: Series,
    *,
    out_reach: float,
    in_reach: float,
    sync_s: float,
    max_lag_s: float,
    min_dwell_s: float,
    taken: Sequence[tuple[float, float]] = (),
) -> list[Half | None]:
    """The exchange read as complementary pairs, ``None`` for anything else, in time order.

    ``taken`` are spans (start_s, end_s) whose moves another game claims: a
    pair with a move inside one is no half.
    """
    moves = series.arm_moves(out_reach, in_reach)
    end_s = float(series.t_s[-1]) if len(series.t_s) else 0.0
    ball = sorted(e.t_s for e in series.events if e.kind in ("grasp", "release"))
    moments = slots(moves, sync_s)
    timed: list[tuple[float, Half | None]] = [(t, None) for t in ball]

    def ball_between(a_s: float, b_s: float) -> bool:
        return any(a_s <= t <= b_s for t in ball)

    k = 0
    while k < len(moments):
        moment = moments[k]
        if len(moment) == 2:
            first, second = moment
            leader, nxt = -1, k + 1
        else:
            first = moment[0]
            following = moments[k + 1] if k + 1 < len(moments) else []
            if (
                len(following) == 1
                and following[0].seat != first.seat
                and following[0].t_s - first.t_s <= max_lag_s
                and not ball_between(first.t_s, following[0].t_s)
            ):
                second, leader, nxt = following[0], first.seat, k + 2
            else:  # nobody answered this move
                timed.append((first.t_s, None))
                k += 1
                continue
        dwell = (moments[nxt][0].t_s if nxt < len(moments) else end_s) - second.t_s
        claimed = any(a <= m.t_s <= b for a, b in taken for m in (first, second))
        if first.out != second.out and dwell >= min_dwell_s and not claimed:
            extender = first.seat if first.out else second.seat
            timed.append((first.t_s, Half(extender, leader, first.t_s, second.t_s)))
        else:  # mirroring, the opposite configuration not held, or a feint's
            timed.append((first.t_s, None))
        k = nxt
    timed.sort(key=lambda item: (item[0], item[1] is not None))
    return [h for _, h in timed]


def detect(
    trajectory: Trajectory,
    *,
    out_reach: float = EXTENDED_REACH,
    in_reach: float = RETRACTED_REACH,
    sync_s: float = 0.25,
    max_lag_s: float = 2.5,
    min_dwell_s: float = 0.3,
    max_gap_s: float = 6.0,
    max_tempo_ratio: float = 2.0,
) -> list[Detection]:
    """Runs of complementary arm moves (see the module docstring)."""
    series = Series(trajectory)
    found = halves(
        series,
        out_reach=out_reach,
        in_reach=in_reach,
        sync_s=sync_s,
        max_lag_s=max_lag_s,
        min_dwell_s=min_dwell_s,
        taken=[
            (c.start_s, c.end_s)
            for d in feint.detect(trajectory, out_reach=out_reach, in_reach=in_reach)
            for c in d.cycles
        ],
    )
    detections: list[Detection] = []
    run: list[Half] = []

    def close() -> None:
        cycles = [(run[i], run[i + 1]) for i in range(0, len(run) - 1, 2)]
        if cycles:
            spans = tuple(series.cycle(a.start_s, b.end_s) for a, b in cycles)
            detections.append(Detection(NAME, (0, 1), run[0].extender, spans))

    for half in found:
        if half is None:
            close()
            run = []
            continue
        if run and (half.extender == run[-1].extender or half.start_s - run[-1].end_s > max_gap_s):
            close()
            run = []
        elif run and not _steady([*run, half], max_tempo_ratio):
            dangling = run[-1] if len(run) % 2 else None
            close()
            run = [dangling] if dangling is not None else []
        elif len(run) % 2 and len(run) > 1 and _form(run[-1], half) != _form(run[0], run[1]):
            dangling = run[-1]
            close()
            run = [dangling]
        run.append(half)
    close()
    return detections


def _steady(run: list[Half], max_ratio: float) -> bool:
    """Whether the intervals between the halves' onsets differ at most by ``max_ratio``."""
    intervals = [b.start_s - a.start_s for a, b in itertools.pairwise(run)]
    if len(intervals) < 2:
        return True
    return max(intervals) <= max_ratio * min(intervals)


def _form(first: Half, second: Half) -> tuple[int, int]:
    """Who led each half of a cycle: 0 its initiator, 1 the partner, -1 both together."""
    initiator = first.extender

    def role(h: Half) -> int:
        return -1 if h.leader < 0 else int(h.leader != initiator)

    return role(first), role(second)

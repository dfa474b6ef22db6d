"""Scripted performances of each game in the real env (for the detector tests).

A choreography is a joint script: (seconds, seat_0 target, seat_1 target)
segments, written for initiator A = seat 0; :func:`mirror` swaps the roles.
The script player and :func:`perform` live in :mod:`cocreate_ma.testing`
(detector authors use them from the installed package); this file keeps the
bundled games' scripts.
"""

from __future__ import annotations

from collections.abc import Sequence

from cocreate_ma.testing import CLOSED as C
from cocreate_ma.testing import OPEN as O
from cocreate_ma.testing import Scripted, Segment, perform
from cocreate_ma.testing import swap_seats as mirror

__all__ = ["C", "O", "Scripted", "Segment", "mirror", "perform"]


def flip(script: Sequence[Segment]) -> list[Segment]:
    """The same segments with the roles of the two seats exchanged (for halves)."""
    return mirror(script)


# -------------------------------------------------------------- passing
def hand_over() -> list[Segment]:
    """Seat 0 hands the ball to seat 1."""
    return [
        (1.0, (0.9, 0.5, C), (0.9, 0.5, C)),
        (0.4, (0.9, 0.5, O), (0.9, 0.5, C)),
        (1.0, (0.2, 0.5, O), (0.2, 0.5, C)),
    ]


def dropped_pass() -> list[Segment]:
    """Seat 0 lets go with nobody there: the ball falls half-way."""
    return [
        (1.0, (0.9, 0.5, C), (0.2, 0.5, O)),
        (1.5, (0.9, 0.5, O), (0.2, 0.5, O)),
        (0.5, (0.2, 0.5, O), (0.2, 0.5, O)),
    ]


def passing(k: int) -> list[Segment]:
    return [seg for _ in range(k) for seg in hand_over() + flip(hand_over())]


# -------------------------------------------------------------- rolling
def roll(strength: float = 0.9) -> list[Segment]:
    """Seat 0 rolls the ball along the floor; seat 1 catches it low."""
    return [
        (0.8, (0.1, 0.0, C), (0.5, 0.0, C)),
        (0.1, (strength, 0.0, C), (0.5, 0.0, C)),
        (0.3, (strength, 0.0, O), (0.5, 0.0, C)),
        (2.0, (0.3, 0.5, O), (0.5, 0.0, C)),
    ]


def weak_roll() -> list[Segment]:
    """A roll that stops before the middle; the roller fetches it back."""
    return [
        (0.8, (0.1, 0.0, C), (0.5, 0.0, C)),
        (0.3, (0.1, 0.0, O), (0.5, 0.0, C)),
        (1.0, (0.05, 0.5, O), (0.5, 0.0, C)),
        (2.0, (0.1, 0.0, C), (0.5, 0.0, C)),
    ]


def rolling(k: int) -> list[Segment]:
    return [seg for _ in range(k) for seg in roll() + flip(roll())]


def low_roll() -> list[Segment]:
    """A roll let go a little above the floor: it lands on the roller's side, then rolls across."""
    return [
        (0.8, (0.1, 0.05, C), (0.5, 0.0, C)),
        (0.1, (0.9, 0.05, C), (0.5, 0.0, C)),
        (0.3, (0.9, 0.05, O), (0.5, 0.0, C)),
        (2.0, (0.3, 0.5, O), (0.5, 0.0, C)),
    ]


def rolling_landing(k: int) -> list[Segment]:
    """A rolling game whose outgoing roll first lands on the roller's side.

    Seen transfer by transfer, the outgoing half is a drop on the roller's
    side picked up low by the other, and the roll back returns the ball.
    """
    return [seg for _ in range(k) for seg in low_roll() + flip(roll())]


# -------------------------------------------------------------- dropping and taking
def drop_take_cycle() -> list[Segment]:
    """Seat 0 drops on its side; seat 1 picks it up and hands it back."""
    return [
        (1.0, (0.7, 0.3, C), (0.3, 0.5, O)),
        (1.6, (0.7, 0.3, O), (0.88, 0.3, O)),  # drop; the picker comes over it
        (1.2, (0.3, 0.5, O), (0.88, 0.0, C)),  # and goes down to it, closing its hand
        (1.0, (0.9, 0.5, C), (0.9, 0.5, C)),  # hands it over
        (0.4, (0.9, 0.5, C), (0.9, 0.5, O)),
        (1.0, (0.7, 0.3, C), (0.3, 0.5, O)),
    ]


def drop_rolled_back() -> list[Segment]:
    """Seat 0 drops on its side; seat 1 picks it up and rolls it back along the floor."""
    return [
        (1.0, (0.7, 0.3, C), (0.3, 0.5, O)),
        (1.6, (0.7, 0.3, O), (0.88, 0.3, O)),  # drop; the picker comes over it
        (1.2, (0.3, 0.5, O), (0.88, 0.0, C)),  # and goes down to it, closing its hand
        (1.0, (0.5, 0.0, O), (0.1, 0.0, C)),  # draws it back low
        (0.1, (0.5, 0.0, C), (0.9, 0.0, C)),  # and rolls it
        (0.3, (0.5, 0.0, C), (0.9, 0.0, O)),
        (1.5, (0.5, 0.0, C), (0.3, 0.5, O)),  # the dropper catches it low
        (1.0, (0.7, 0.3, C), (0.3, 0.5, O)),
    ]


def drop_nobody_takes() -> list[Segment]:
    return [
        (1.0, (0.7, 0.3, C), (0.3, 0.5, O)),
        (2.0, (0.7, 0.3, O), (0.3, 0.5, O)),
        (1.0, (0.75, 0.0, O), (0.3, 0.5, O)),
        (1.0, (0.75, 0.0, C), (0.3, 0.5, O)),  # the dropper picks it up itself
        (1.0, (0.7, 0.3, C), (0.3, 0.5, O)),
    ]


def drop_take(k: int) -> list[Segment]:
    return [seg for _ in range(k) for seg in drop_take_cycle()]


# -------------------------------------------------------------- feint
def feint_cycle() -> list[Segment]:
    """Seat 0 offers the ball, seat 1 reaches, seat 0 pulls back, seat 1 pulls back."""
    return [
        (1.0, (0.9, 0.5, C), (0.3, 0.5, O)),
        (1.0, (0.9, 0.5, C), (0.8, 0.5, O)),
        (1.0, (0.2, 0.5, C), (0.8, 0.5, O)),
        (1.0, (0.2, 0.5, C), (0.2, 0.5, O)),
    ]


def feint(k: int) -> list[Segment]:
    return [seg for _ in range(k) for seg in feint_cycle()]


# -------------------------------------------------------------- complementary arms
def complementary(k: int) -> list[Segment]:
    """Seat 1 goes out first (alone), then k cycles of opposite arm moves."""
    prelude = [(1.5, (0.2, 0.5, O), (0.9, 0.5, O))]
    cycle = [(1.5, (0.9, 0.5, O), (0.2, 0.5, O)), (1.5, (0.2, 0.5, O), (0.9, 0.5, O))]
    return prelude + cycle * k + [(1.0, (0.2, 0.5, O), (0.9, 0.5, O))]


def complementary_holding(k: int) -> list[Segment]:
    """:func:`complementary` with seat 0 holding the ball all along (start it at seat_0).

    Seat 1 goes out at the very moment seat 0 pulls back: no reach for the ball.
    """
    return [(s, (a[0], a[1], C), b) for s, a, b in complementary(k)]


def paper_complementary(
    k: int, spacing_s: float, rest_s: float = 3.0, holder: int | None = None
) -> list[Segment]:
    """The paper's complementary example, its four moves ``spacing_s`` apart.

    "The robot extending its arms, the partner pulling back her arms, the
    robot pulling back its arms, and the partner extending her arms", done
    ``k`` consecutive times, the robot in seat 0. The partner has held her
    arm out for ``rest_s`` before the robot's first move. ``holder`` keeps
    its hand closed throughout (start the ball in its hand).
    """
    g = [C if holder == seat else O for seat in (0, 1)]
    robot_in, robot_out = (0.2, 0.5, g[0]), (0.9, 0.5, g[0])
    partner_in, partner_out = (0.2, 0.5, g[1]), (0.9, 0.5, g[1])
    cycle = [
        (spacing_s, robot_out, partner_out),  # the robot extends
        (spacing_s, robot_out, partner_in),  # the partner pulls back
        (spacing_s, robot_in, partner_in),  # the robot pulls back
        (spacing_s, robot_in, partner_out),  # the partner extends
    ]
    return [(rest_s, robot_in, partner_out), *cycle * k, (1.0, robot_in, partner_out)]


def feint_lead(lead_s: float) -> list[Segment]:
    """A feint cycle whose reacher's arm is commanded out ``lead_s`` before the pull-back."""
    return [
        (1.0, (0.9, 0.5, C), (0.3, 0.5, O)),
        (lead_s, (0.9, 0.5, C), (0.7, 0.5, O)),
        (1.0, (0.2, 0.5, C), (0.7, 0.5, O)),
        (1.0, (0.2, 0.5, C), (0.2, 0.5, O)),
    ]


def rest(seconds: float) -> list[Segment]:
    """Both hands back and still, seat 0 keeping whatever it holds."""
    return [(seconds, (0.2, 0.5, C), (0.2, 0.5, O))]


def one_sided_arms() -> list[Segment]:
    """Seat 0 moves its arm in and out; seat 1 never answers."""
    return [(1.5, (0.9, 0.5, O), (0.3, 0.5, O)), (1.5, (0.2, 0.5, O), (0.3, 0.5, O))] * 3


# -------------------------------------------------------------- a game no detector names
def drop_across() -> list[Segment]:
    """Seat 0 drops the ball on seat 1's side; seat 1 picks it up (a half of 'drop across')."""
    return [
        (1.2, (0.9, 0.3, C), (0.8, 0.3, O)),  # seat 0 carries it over; seat 1 comes over it
        (0.5, (0.9, 0.3, O), (0.8, 0.3, O)),  # drop: it lands past the middle
        (1.0, (0.2, 0.5, O), (0.8, 0.0, C)),  # seat 1 goes down to it, closing its hand
        (0.6, (0.2, 0.5, O), (0.8, 0.0, C)),  # and picks it up
        (0.6, (0.2, 0.5, O), (0.5, 0.3, C)),
    ]


def drop_across_game(k: int) -> list[Segment]:
    """``k`` cycles, then the last picker carries the ball over again (so every half is whole)."""
    halves = [seg for _ in range(k) for seg in drop_across() + flip(drop_across())]
    return halves + drop_across()[:1]


def in_world(script: Sequence[Segment], world: str) -> list[Segment]:
    """The same motions in another named world: every posture moved to its place there.

    The scripts above are written in the paper world's ego units; a posture
    maps to the world point it names there, and then to that point's posture
    in ``world`` (clipped to the hand's range), so the hands go to the same
    places wherever the grid's units differ.
    """
    from cocreate_ma.world.config import WorldConfig, world_preset

    paper, there = WorldConfig(), world_preset(world)

    def moved(posture: tuple[float, float, float]) -> tuple[float, float, float]:
        reach, height, grasp = posture
        x = -paper.seat_distance_m + paper.reach_min_m + reach * paper.reach_range_m
        lift = height * paper.height_range_m
        new_reach = (x + there.seat_distance_m - there.reach_min_m) / there.reach_range_m
        new_height = lift / there.height_range_m
        return (min(max(new_reach, 0.0), 1.0), min(max(new_height, 0.0), 1.0), grasp)

    return [(s, moved(a), moved(b)) for s, a, b in script]


#: Each bundled game's script (as a function of its cycles) and where the ball starts.
GAMES = {
    "passing": (passing, "seat_0"),
    "rolling": (rolling, "seat_0"),
    "drop_take": (drop_take, "seat_0"),
    "feint": (feint, "seat_0"),
    "complementary": (complementary, "middle"),
}

"""The detectors' failure classes (issue 10), on scripted sessions in the real world."""

from __future__ import annotations

import itertools

import choreography as ch
import numpy as np
import pytest

from cocreate_ma import games
from cocreate_ma.games import chance, drop_take, feint
from cocreate_ma.games.base import Series

pytestmark = pytest.mark.slow


def found(trajectory, game=None):
    catalogue = games.detect(trajectory, discover_motifs=False)
    return [d for d in catalogue.detections if game is None or d.game == game]


def summary(trajectory):
    return [(d.game, d.n_cycles, d.initiator) for d in found(trajectory)]


# ------------------------------------------------ 1. a roll back is no hand-back
def test_a_rolling_game_whose_rolls_land_is_rolling_and_not_drop_take():
    trajectory = ch.perform(ch.rolling_landing(2), "seat_0")
    # the outgoing roll lands on the roller's side before rolling across ...
    lands = [e for e in trajectory.events if e.kind == "land"]
    assert lands and lands[0].x_m < 0
    # ... and still it is one game, claimed by one detector
    assert summary(trajectory) == [("rolling", 2, 0)]


def test_a_drop_rolled_back_along_the_floor_is_not_drop_take():
    trajectory = ch.perform(ch.drop_rolled_back() * 2, "seat_0")
    # dropped, picked up by seat 1, rolled back and caught by seat 0, twice
    grasps = [e.seat for e in trajectory.events if e.kind == "grasp"]
    assert grasps == [1, 0, 1, 0]
    assert sum(e.kind == "roll_start" for e in trajectory.events) == 2
    assert not found(trajectory, "drop_take")


def test_the_hand_back_of_drop_take_is_hand_to_hand():
    trajectory = ch.perform(ch.drop_take(2), "seat_0")
    series = Series(trajectory)
    moves = drop_take.transfers(series.events)
    hand_backs = [
        hand
        for drop, hand in itertools.pairwise(moves)
        if drop_take.is_drop_pick(drop, low_m=0.2, max_pick_s=10.0)
        and drop_take.is_hand_back(series, hand, drop, max_flight_s=2.0)
    ]
    assert len(hand_backs) == 2
    assert all(h.duration_s < 0.5 and h.release.z_m > 0.2 for h in hand_backs)


# ------------------------------------------------ 2. feint: B reaches while A is still out
def test_complementary_arms_played_holding_the_ball_are_not_feint():
    trajectory = ch.perform(ch.complementary_holding(2), "seat_0")
    assert Series(trajectory).held_throughout(0, 1.0, float(trajectory.column("t_s")[-1]))
    assert summary(trajectory) == [("complementary", 2, 0)]


def _lead(trajectory):
    """Seat 1's reach going out, before seat 0's pull-back begins, in the first cycle."""
    series = Series(trajectory)
    moves = series.arm_moves()
    a_out = next(m for m in moves if m.seat == 0 and m.out)
    a_in = next(m for m in moves if m.seat == 0 and not m.out and m.t_s > a_out.t_s)
    b_out = next(m for m in moves if m.seat == 1 and m.out and m.t_s > a_out.t_s)
    return feint.pull_back_start(series, 0, a_out.t_s, a_in.t_s) - b_out.t_s


@pytest.mark.parametrize(("lead_s", "is_feint"), [(0.25, False), (0.6, True)])
def test_the_reach_must_lead_the_pull_back_by_the_minimum_lead(lead_s, is_feint):
    trajectory = ch.perform(ch.feint_lead(lead_s) * 2, "seat_0")
    lead = _lead(trajectory)
    assert (
        0 < lead < 0.2 if not is_feint else lead > 0.2
    )  # out before the pull-back, or well before
    assert bool(found(trajectory, "feint")) == is_feint
    assert not found(trajectory, "complementary")


# ------------------------------------------------ 3. the paper's complementary example
@pytest.mark.parametrize("spacing_s", [1.0, 1.5, 2.0])
def test_the_papers_complementary_example_evenly_spaced(spacing_s):
    trajectory = ch.perform(ch.paper_complementary(2, spacing_s), "middle")
    (detection,) = found(trajectory)
    assert (detection.game, detection.n_cycles, detection.initiator) == ("complementary", 2, 0)
    # a cycle runs from the robot's extension to the partner's extension
    (first, second) = detection.cycles
    assert first.end_s - first.start_s == pytest.approx(3 * spacing_s, abs=0.2)
    assert second.start_s - first.start_s == pytest.approx(4 * spacing_s, abs=0.2)


def test_the_papers_example_with_seats_swapped():
    trajectory = ch.perform(ch.paper_complementary(2, 1.5), "middle", swap=True)
    assert summary(trajectory) == [("complementary", 2, 1)]


@pytest.mark.parametrize(
    ("holder", "expected"), [(0, ("complementary", 3, 0)), (1, ("feint", 3, 1))]
)
def test_the_papers_example_with_the_ball_in_one_hand(holder, expected):
    """Held by the robot, it stays complementary; held by the partner, it is her feint."""
    script = ch.paper_complementary(3, 1.5, holder=holder)
    trajectory = ch.perform(script, f"seat_{holder}")
    assert Series(trajectory).held_throughout(holder, 0.5, float(trajectory.column("t_s")[-1]))
    assert summary(trajectory) == [expected]


def test_a_partner_who_copies_is_not_complementary_however_it_is_spaced():
    """A out, B out, A in, B in (mirroring) is the same cycle read from B: not complementary."""
    for spacing_s in (1.0, 2.0):
        script = [
            (spacing_s, (0.9, 0.5, ch.O), (0.2, 0.5, ch.O)),
            (spacing_s, (0.9, 0.5, ch.O), (0.9, 0.5, ch.O)),
            (spacing_s, (0.2, 0.5, ch.O), (0.9, 0.5, ch.O)),
            (spacing_s, (0.2, 0.5, ch.O), (0.2, 0.5, ch.O)),
        ] * 3
        assert not found(ch.perform(script, "middle"), "complementary")


def test_complementary_pairs_that_change_form_or_pace_are_not_one_game():
    # the first cycle with the robot leading, the second with both together
    both = ch.complementary(1)[1:3]
    script = (
        ch.paper_complementary(1, 1.5)[:-1] + both + [(1.0, (0.2, 0.5, ch.O), (0.9, 0.5, ch.O))]
    )
    assert [d.n_cycles for d in found(ch.perform(script, "middle"), "complementary")] == [1, 1]
    # the same two cycles, the second one 2.5 times slower
    script = ch.paper_complementary(1, 0.8)[:-1] + ch.paper_complementary(1, 2.0)[1:]
    assert [d.n_cycles for d in found(ch.perform(script, "middle"), "complementary")] == [1, 1]


# ------------------------------------------------ 4. the chance baseline
SHIFT_GAMES = ch.GAMES


@pytest.mark.parametrize("game", SHIFT_GAMES)
def test_the_time_shifted_surrogate_of_a_real_game_is_not_that_game(game):
    script, start = SHIFT_GAMES[game]
    trajectory = ch.perform(script(2) + ch.rest(24.0), start)
    assert games.detect(trajectory, discover_motifs=False).reciprocated(game)
    surrogate = chance.detect_shifted(trajectory)
    assert not surrogate.reciprocated(game)
    assert not surrogate.games()


def test_the_surrogate_moves_seat_1_and_keeps_seat_0_and_the_ball():
    trajectory = ch.perform(ch.passing(2) + ch.rest(20.0), "seat_0")
    n = len(trajectory)
    rows = n // 3
    shifted = chance.time_shift(trajectory, rows * 0.05)
    assert len(shifted) == n and shifted.meta["surrogate"]["rows"] == rows
    for name in ("t_s", "seat0_reach", "ball_x_m", "ball_on_floor"):
        assert np.array_equal(shifted.column(name), trajectory.column(name))
    assert np.array_equal(
        shifted.column("seat1_reach"), np.roll(trajectory.column("seat1_reach"), rows)
    )
    kinds = sorted((e.kind, e.subject, e.seat) for e in trajectory.events)
    assert sorted((e.kind, e.subject, e.seat) for e in shifted.events) == kinds
    grasps = [e.t_s for e in trajectory.events if e.kind == "grasp" and e.seat == 1]
    moved = [e.t_s for e in shifted.events if e.kind == "grasp" and e.seat == 1]
    assert moved == pytest.approx([t + rows * 0.05 for t in grasps])
    # each seat's holding goes with its own record; never two hands at once
    holder = shifted.column("holder")
    assert np.array_equal(
        holder == 1,
        np.roll(trajectory.column("holder") == 1, rows) & ~(trajectory.column("holder") == 0),
    )
    # shifting back round the circle gives the session again
    back = chance.time_shift(shifted, (n - rows) * 0.05)
    assert np.array_equal(back.column("seat1_reach"), trajectory.column("seat1_reach"))
    assert trajectory.table.column("holder").type == shifted.table.column("holder").type


def test_a_shift_of_ten_seconds_or_less_is_refused():
    trajectory = ch.perform(ch.feint(1) + ch.rest(20.0), "seat_0")
    seconds = float(len(trajectory)) * 0.05
    for shift_s in (0.0, 10.0, seconds - 10.0):
        with pytest.raises(ValueError, match="more than 10"):
            chance.time_shift(trajectory, shift_s)
    chance.time_shift(trajectory, 10.5)

"""The pure rules of cocreate_ma.world.reach."""

from __future__ import annotations

import math

import pytest

from cocreate_ma.world.reach import closest_approach, stop_at_a_pinched_ball


@pytest.mark.parametrize(
    ("start", "end", "least"),
    [
        ((0.3, 0.0), (-0.3, 0.0), 0.0),  # passes straight through
        ((0.3, 0.1), (-0.3, 0.1), 0.1),  # passes by, 0.1 off
        ((0.3, 0.0), (0.2, 0.0), 0.2),  # still closing in: the end is nearest
        ((0.2, 0.0), (0.3, 0.0), 0.2),  # moving away: the start is nearest
        ((0.1, 0.1), (0.1, 0.1), math.hypot(0.1, 0.1)),  # not moving
    ],
)
def test_closest_approach_over_a_straight_segment(start, end, least):
    assert closest_approach(start, end) == pytest.approx(least)


def test_two_hands_closing_in_on_a_ball_end_touching_it():
    hands, ball = [(-0.2, 0.05), (0.2, 0.05)], (0.0, 0.05)
    vels = [[2.0, 0.0], [-2.0, 0.0]]
    stop_at_a_pinched_ball(hands, ball, vels, touch_m=0.09, dt_s=0.1)
    assert vels[0] == pytest.approx([1.1, 0.0]) and vels[1] == pytest.approx([-1.1, 0.0])


def test_a_hand_that_does_not_reach_the_ball_leaves_both_alone():
    hands, ball = [(-0.2, 0.05), (0.5, 0.05)], (0.0, 0.05)
    vels = [[2.0, 0.0], [-2.0, 0.0]]
    stop_at_a_pinched_ball(hands, ball, vels, touch_m=0.09, dt_s=0.1)
    assert vels == [[2.0, 0.0], [-2.0, 0.0]]

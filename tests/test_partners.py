"""Partner models: the contract, their responses, and that none plays alone."""

from __future__ import annotations

import pytest
from helpers import Script

import cocreate_ma
from cocreate_ma import games
from cocreate_ma.session import run_session
from cocreate_ma.testing import check_player
from partners._template import Mimic
from partners.baselines import RandomPlayer
from partners.counterpoint import Counterpoint
from partners.passer import ResponsivePasser
from partners.picker import Picker
from partners.reacher import Reacher
from partners.roller import Roller
from partners.waiter import Waiter

pytestmark = pytest.mark.slow

PARTNERS = [ResponsivePasser, Roller, Picker, Reacher, Counterpoint, Waiter, Mimic]


@pytest.mark.parametrize("cls", [*PARTNERS, RandomPlayer], ids=lambda c: c.__name__)
def test_partner_meets_the_player_contract(cls):
    check_player(cls, steps=200)


def transfers(trajectory):
    return [
        (round(e.t_s, 2), e.kind, e.seat)
        for e in trajectory.events
        if e.kind in ("grasp", "release")
    ]


def run(partner, script, ball_start="seat_0", seconds=12.0, seed=1):
    env = cocreate_ma.parallel_env(duration_s=seconds, ball_start=ball_start)
    return run_session(env, [script, partner], seed)


def grasps(trajectory, seat):
    return [e for e in trajectory.events if e.kind == "grasp" and e.seat == seat]


def test_passer_takes_an_offered_ball_and_passes_it_back():
    other = Script(
        (1.0, (0.3, 0.5, 0.8)),
        (2.5, (0.9, 0.5, 0.8)),
        (3.5, (0.9, 0.5, 0.0)),
        (5.0, (0.3, 0.5, 0.0)),
        (12, (0.9, 0.5, 0.8)),
    )
    t = run(ResponsivePasser(), other)
    assert grasps(t, 1) and grasps(t, 0)  # it took it, and the other got it back
    assert grasps(t, 1)[0].t_s < grasps(t, 0)[0].t_s
    assert not [e for e in t.events if e.kind == "land"]  # hand to hand, never dropped


def test_roller_catches_and_rolls_back():
    other = Script(
        (0.7, (0.1, 0.0, 0.8)),
        (0.8, (0.9, 0.0, 0.8)),
        (3.0, (0.9, 0.0, 0.0)),
        (12, (0.5, 0.0, 0.8)),
    )
    t = run(Roller(), other)
    rolled_back = [
        e for e in t.events if e.kind == "cross" and e.seat == 0 and e.t_s > grasps(t, 1)[0].t_s
    ]
    assert grasps(t, 1) and rolled_back
    assert grasps(t, 0)  # the other caught it low


def test_picker_picks_up_a_drop_and_hands_it_back():
    other = Script(
        (1.0, (0.7, 0.3, 0.8)),
        (1.5, (0.7, 0.3, 0.0)),
        (4.0, (0.4, 0.5, 0.0)),
        (12, (0.9, 0.5, 0.8)),
    )
    t = run(Picker(), other)
    kinds = [k for _, k, _ in transfers(t)]
    assert kinds[:2] == ["release", "grasp"] and grasps(t, 1) and grasps(t, 0)


def test_reacher_reaches_when_the_other_extends():
    other = Script(
        (1.0, (0.3, 0.5, 0.8)),
        (2.5, (0.9, 0.5, 0.8)),
        (4.0, (0.2, 0.5, 0.8)),
        (12, (0.2, 0.5, 0.8)),
    )
    t = run(Reacher(), other)
    reach = t.column("seat1_reach")
    time = t.column("t_s")
    assert reach[(time > 2.0) & (time < 2.6)].max() > 0.6  # reached out
    assert reach[time > 6.0].max() < 0.4  # and pulled back after the other did


def test_counterpoint_moves_against_the_other():
    other = Script((2, (0.9, 0.5, 0.0)), (4, (0.2, 0.5, 0.0)), (6, (0.9, 0.5, 0.0)))
    t = run(Counterpoint(), other, ball_start="middle", seconds=6)
    reach, time = t.column("seat1_reach"), t.column("t_s")
    assert reach[(time > 1.5) & (time < 2.0)].mean() < 0.35
    assert reach[(time > 3.5) & (time < 4.0)].mean() > 0.65


@pytest.mark.parametrize("cls", PARTNERS, ids=lambda c: c.__name__)
@pytest.mark.parametrize("start", ["seat_1", "middle"])
def test_no_partner_plays_a_game_alone(cls, start):
    """Against a player that never moves, no game is found and the ball stays with the partner.

    The roller rolls the ball toward the other; the valley floor brings an
    unanswered roll back to the middle, where the roller fetches it again: a
    person trying again, not a game, since the other never takes part.
    """
    still = Script((1e9, (0.3, 0.5, 0.2)))
    t = run(cls(), still, ball_start=start, seconds=40, seed=2)
    assert not grasps(t, 0)
    assert not games.detect(t).detections
    if cls is not Roller:
        assert len([e for e in t.events if e.kind == "grasp"]) <= 1
        # Fetching the ball from the middle, holding it out and taking it back: at most 3.
        assert len([e for e in t.events if e.kind == "cross"]) <= 3


def test_timing_parameters_are_validated():
    with pytest.raises(ValueError, match="reaction_median_s"):
        ResponsivePasser(reaction_median_s=-1)
    with pytest.raises(ValueError, match="rest"):
        Picker(rest=(2.0, 0.5))
    with pytest.raises(ValueError, match="p_take"):
        Waiter(p_take=1.5)


def test_human_timing_varies_with_the_seed():
    other = Script((1.0, (0.3, 0.5, 0.8)), (12, (0.9, 0.5, 0.8)))
    firsts = set()
    for seed in range(4):
        t = run(ResponsivePasser(), other, seed=seed, seconds=4)
        modes = [i.get("mode") for i in t.infos(1)]
        firsts.add(modes.index("take"))
    assert len(firsts) > 1  # reaction times are drawn, not fixed


def test_a_partner_aims_with_the_reach_of_the_world_it_is_in(make_env):
    """The session hands its world to the partners (UsesWorld) before they reset."""
    from cocreate_ma.players import UsesWorld
    from cocreate_ma.world.observation import DEFAULT_GEOMETRY, Geometry, View

    passer = ResponsivePasser()
    assert isinstance(passer, UsesWorld) and passer.geometry == DEFAULT_GEOMETRY
    env = make_env(duration_s=0.5, ball_radius_m=0.08, hand_radius_m=0.05)
    run_session(env, [Waiter(), passer], seed=1)
    big = Geometry.of(env.world.config)
    assert passer.geometry == big and big.grip_reach > DEFAULT_GEOMETRY.grip_reach
    # Its grip target puts the hand a grip reach (hand and ball radii) behind the ball.
    from partners.human import grip_target

    vector = env.observation_space("seat_1").sample()
    reach, _ = grip_target(View(vector, passer.geometry))
    assert reach == pytest.approx(float(View(vector).ball_reach) - big.grip_reach)

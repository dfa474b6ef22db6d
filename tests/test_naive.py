"""The naive participant: responds, proposes, learns, gets bored; seeds are people."""

from __future__ import annotations

import math
import statistics
from pathlib import Path

import numpy as np
import pytest
from helpers import Script

import cocreate_ma
from cocreate_ma import games
from cocreate_ma.players import registry as roster
from cocreate_ma.session import SessionOptions, run_session
from cocreate_ma.testing import check_player
from partners.baselines import RandomPlayer, Still
from partners.naive import POPULATION, NaiveParticipant
from partners.passer import ResponsivePasser
from partners.roller import Roller

pytestmark = pytest.mark.slow

#: Timing fixed where a test needs a prompt, attentive person.
ATTENTIVE = {"reaction_median_s": 0.3, "lapse_rate_per_s": 0.0, "hold_s": 0.6}


def run(other, participant, ball_start="seat_0", seconds=12.0, seed=1):
    env = cocreate_ma.parallel_env(duration_s=seconds, ball_start=ball_start)
    try:
        return run_session(env, [other, participant], seed)
    finally:
        env.close()


def grasps(trajectory, seat):
    return [e for e in trajectory.events if e.kind == "grasp" and e.seat == seat]


def test_meets_the_player_contract():
    check_player(NaiveParticipant, steps=200)


def test_is_the_naive_participant_alias():
    assert roster.resolve("naive_participant") is NaiveParticipant
    assert roster.build("naive_participant", {"hold_s": 0.5}).hold_s == 0.5


def test_takes_an_offered_ball():
    other = Script((1.0, (0.3, 0.5, 0.8)), (2.5, (0.9, 0.5, 0.8)), (4.0, (0.9, 0.5, 0.0)))
    t = run(other, NaiveParticipant(**ATTENTIVE), seconds=6)
    assert grasps(t, 1) and grasps(t, 1)[0].t_s < 4.5
    taken = grasps(t, 1)[0].t_s
    assert not [e for e in t.events if e.kind == "land" and e.t_s < taken]  # not dropped first


def test_picks_up_a_resting_ball():
    """A ball dropped in the middle, which the other leaves lying, is fetched from the floor."""
    t = run(Still(), NaiveParticipant(**ATTENTIVE, fetch_after_s=0.5), "middle", seconds=8)
    assert t.column("holder")[0] == -1  # lying free at the start
    assert grasps(t, 1) and grasps(t, 1)[0].t_s > 0.5
    assert grasps(t, 1)[0].z_m < 0.15  # from the floor


def test_seeds_are_different_participants_and_given_parameters_are_kept():
    p = NaiveParticipant(hold_s=0.5)
    drawn = []
    for seed in (0, 1, 2, 0):
        p.reset(seed)
        drawn.append(dict(p.participant))
    assert drawn[0] == drawn[3]  # the same seed, the same person
    for name in POPULATION:
        values = {d[name] for d in drawn[:3]}
        assert len(values) == (1 if name == "hold_s" else 3), name
    assert {d["hold_s"] for d in drawn} == {0.5} and p.hold_s == 0.5
    assert p.reaction_median_s == drawn[0]["reaction_median_s"]  # drawn timing is used
    assert "hold_s" not in p.drawn_parameters and "boredom_rate" in p.drawn_parameters


def test_the_record_shows_the_participant():
    t = run(Still(), NaiveParticipant(), seconds=1, seed=5)
    infos = t.infos(1)
    p = NaiveParticipant()
    p.reset(np.random.SeedSequence(5).spawn(3)[2])  # the seat's seed in a session
    assert infos[1]["participant"] == pytest.approx(p.participant)
    assert "seat1_value_roll" in t.table.column_names


def test_proposes_with_no_input_from_the_other():
    """Facing someone who never moves, it holds out, rolls, drops or extends now and then."""
    p = NaiveParticipant(**ATTENTIVE, proposal_rate_per_s=0.3)
    t = run(Still(), p, ball_start="seat_1", seconds=40, seed=3)
    proposals = [o for _, o, proposal in p.options.uses if proposal]
    assert len(proposals) >= 4 and len(set(proposals)) >= 2
    assert t.column("seat1_reach").max() > 0.6  # it reached out
    assert np.nansum(t.column("seat1_proposal")) == len(proposals)
    assert not grasps(t, 0) and not games.detect(t).games()  # nothing answered: no game


def test_never_proposes_when_it_never_does():
    p = NaiveParticipant(**ATTENTIVE, proposal_rate_per_s=0.0, responsiveness=0.0)
    run(Still(), p, ball_start="middle", seconds=20, seed=3)
    assert not [o for _, o, proposal in p.options.uses if proposal]


BALL_OPTIONS = ("hand", "roll", "drop", "show")


def ball_options(participant, other, seconds=40.0, seed=4):
    """Play ``other`` with the ball in the participant's hand; the ball options it used."""
    run(other, participant, ball_start="seat_1", seconds=seconds, seed=seed)
    return [o for _, o, _ in participant.options.uses if o in BALL_OPTIONS]


def roll_share(participant, seed=4):
    """Against a roller: it catches a roll and rolls it back, and ignores a ball held out."""
    return ball_options(participant, Roller(lapse_rate_per_s=0.0), seed=seed)


@pytest.mark.parametrize(
    ("other", "answered", "ignored"),
    [
        (Roller(lapse_rate_per_s=0.0), "roll", "hand"),
        # Takes a ball held out and hands it back; leaves a rolled ball lying.
        (ResponsivePasser(lapse_rate_per_s=0.0, fetch_after_s=math.inf), "hand", "roll"),
    ],
    ids=["roller", "passer"],
)
def test_preference_moves_toward_what_the_other_answers_predictably(other, answered, ignored):
    p = NaiveParticipant(**ATTENTIVE, roll_preference=0.5, boredom_rate=0.0, learning_rate=0.4)
    used = ball_options(p, other)
    start = 0.25  # every option's value before any answer
    assert p.options.values[answered] > 0.5 and p.options.values[ignored] <= start
    later = used[2:]
    assert later.count(answered) >= 0.7 * len(later)


def test_boredom_makes_it_change():
    """Over six sessions: one session holds only five to eight choices."""

    def longest_roll_run(used):
        best = run = 0
        for o in used:
            run = run + 1 if o == "roll" else 0
            best = max(best, run)
        return best

    keen, bored = [], []
    for seed in range(1, 7):
        keen.append(
            roll_share(NaiveParticipant(**ATTENTIVE, roll_preference=0.8, boredom_rate=0.0), seed)
        )
        bored.append(
            roll_share(
                NaiveParticipant(
                    **ATTENTIVE, roll_preference=0.8, boredom_rate=1.0, recovery_s=60.0
                ),
                seed,
            )
        )
    assert max(map(longest_roll_run, bored)) <= 3 < statistics.median(map(longest_roll_run, keen))
    share = [sum(u.count("roll") for u in s) / sum(map(len, s)) for s in (bored, keen)]
    assert share[0] < share[1]


def test_parameters_are_validated():
    with pytest.raises(ValueError, match="roll_preference"):
        NaiveParticipant(roll_preference=1.5)
    with pytest.raises(ValueError, match="boredom_rate"):
        NaiveParticipant(boredom_rate=-1.0)
    with pytest.raises(ValueError, match="recovery_s"):
        NaiveParticipant(recovery_s=0.0)


def test_the_sidecar_records_the_drawn_participant(tmp_path: Path) -> None:
    """The record holds the values the seed drew, not the population's medians."""
    env = cocreate_ma.parallel_env(max_cycles=4)
    participant = NaiveParticipant()
    medians = dict(participant.participant)
    trajectory = run_session(
        env, [RandomPlayer(), participant], seed=3, options=SessionOptions(out_dir=tmp_path)
    )
    env.close()
    recorded = trajectory.meta["players"][1]["params"]
    assert {k: recorded[k] for k in medians} == participant.participant
    assert {k: recorded[k] for k in medians} != medians

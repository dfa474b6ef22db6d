"""Game detectors on real sessions: k performed cycles -> k detected; near-misses."""

from __future__ import annotations

import itertools

import choreography as ch
import pytest

from cocreate_ma import games
from cocreate_ma.games import _template
from cocreate_ma.testing import check_detector, mirror_trajectory

pytestmark = pytest.mark.slow

GAMES = ch.GAMES


def found(trajectory, game=None):
    catalogue = games.detect(trajectory, discover_motifs=False)
    return [d for d in catalogue.detections if game is None or d.game == game]


@pytest.mark.parametrize("game", GAMES)
@pytest.mark.parametrize("k", [1, 2, 3])
def test_k_performed_cycles_are_k_detected_cycles(game, k):
    script, start = GAMES[game]
    trajectory = ch.perform(script(k), start)
    detections = found(trajectory)
    assert [(d.game, d.n_cycles, d.initiator) for d in detections] == [(game, k, 0)]
    assert detections[0].reciprocated == (k >= 2)
    cycles = detections[0].cycles
    assert all(a.end_s <= b.start_s for a, b in itertools.pairwise(cycles))


@pytest.mark.parametrize("game", GAMES)
def test_swapping_the_seats_swaps_the_initiator_and_nothing_else(game):
    script, start = GAMES[game]
    left = found(ch.perform(script(2), start))
    right = found(ch.perform(script(2), start, swap=True))
    assert [d.initiator for d in left] == [0] and [d.initiator for d in right] == [1]
    key = [(d.game, d.n_cycles, [(c.start_s, c.end_s) for c in d.cycles]) for d in left]
    assert key == [(d.game, d.n_cycles, [(c.start_s, c.end_s) for c in d.cycles]) for d in right]


@pytest.mark.parametrize("game", GAMES)
def test_mirrored_trajectory_swaps_the_initiator(game):
    script, start = GAMES[game]
    trajectory = ch.perform(script(2), start)
    assert [d.initiator for d in found(mirror_trajectory(trajectory), game)] == [1]


def test_a_pass_dropped_half_way_does_not_count():
    trajectory = ch.perform(ch.hand_over() + ch.dropped_pass(), "seat_0")
    assert not found(trajectory, "passing")
    # ... and it breaks a run: 1 cycle, the drop, then only a single pass again.
    script = ch.passing(1) + ch.dropped_pass() + ch.hand_over()
    assert [d.n_cycles for d in found(ch.perform(script, "seat_0"), "passing")] == [1]


def test_a_single_feint_is_not_reciprocated():
    (detection,) = found(ch.perform(ch.feint(1), "seat_0"), "feint")
    assert detection.n_cycles == 1 and not detection.reciprocated


def test_an_offer_that_is_taken_is_no_feint():
    script = [*ch.feint_cycle()[:2], (0.5, (0.9, 0.5, ch.O), (0.7, 0.5, ch.C)), *ch.feint(1)]
    trajectory = ch.perform(script, "seat_0")
    assert not [d for d in found(trajectory, "feint") if d.initiator == 0]


def test_a_roll_that_stops_before_the_middle_does_not_count():
    trajectory = ch.perform(ch.weak_roll() + ch.roll(), "seat_0")
    assert not found(trajectory, "rolling")


def test_a_drop_nobody_picks_up_does_not_count():
    trajectory = ch.perform(ch.drop_nobody_takes() * 2, "seat_0")
    assert not found(trajectory, "drop_take")


def test_arms_moving_alone_are_not_complementary():
    assert not found(ch.perform(ch.one_sided_arms(), "middle"), "complementary")


def test_feints_are_not_complementary_arms():
    assert not found(ch.perform(ch.feint(4), "seat_0"), "complementary")


@pytest.mark.parametrize("name", [*games.DETECTORS, "template"])
def test_detectors_pass_their_own_conformance_check(name):
    check_detector(_template.detect if name == "template" else games.DETECTORS[name], seeds=(3,))


def test_agent_values_are_reported_per_cycle():
    trajectory = ch.perform(ch.passing(2), "seat_0")
    (detection,) = found(trajectory, "passing")
    assert detection.cycles[0].agent == {}  # no co-creation agent took part
    assert detection.as_dict()["per_cycle"][1]["start_s"] == detection.cycles[1].start_s


def mirroring(k):
    out = []
    for _ in range(k):
        out += [
            (1.5, (0.9, 0.5, ch.O), (0.3, 0.5, ch.O)),
            (1.5, (0.9, 0.5, ch.O), (0.9, 0.5, ch.O)),
            (1.5, (0.2, 0.5, ch.O), (0.9, 0.5, ch.O)),
            (1.5, (0.2, 0.5, ch.O), (0.2, 0.5, ch.O)),
        ]
    return out


def test_discovery_finds_a_game_no_detector_names():
    """'Drop across': A drops the ball on B's side, B picks it up and drops it on A's."""
    trajectory = ch.perform(ch.drop_across_game(3), "seat_0")
    catalogue = games.detect(trajectory)
    assert not catalogue.detections
    new = [c for c in catalogue.candidates if c.matches is None]
    assert new[0].count == 6  # the half cycle, once per drop (the halves are one motif)
    assert {"A:release", "land", "B:grasp"} <= set(new[0].tokens) or {
        "B:release",
        "land",
        "A:grasp",
    } <= set(new[0].tokens)
    assert new[0].null_mean < 1.0
    assert any(len(c.tokens) == 2 * len(new[0].tokens) and c.count == 3 for c in new)


def test_template_detector_names_the_mirroring_game():
    trajectory = ch.perform(mirroring(4), "middle")
    assert not games.detect(trajectory, discover_motifs=False).detections
    assert [d.n_cycles for d in _template.detect(trajectory)] == [4]


def test_discovery_marks_motifs_of_named_games():
    catalogue = games.detect(ch.perform(ch.passing(3), "seat_0"))
    assert catalogue.candidates and all(c.matches == "passing" for c in catalogue.candidates)


def test_random_players_produce_no_candidates():
    import cocreate_ma
    from cocreate_ma.session import run_session
    from partners.baselines import RandomPlayer

    # Six one-minute sessions (sessions longer than a minute belong in benchmarks/).
    for seed in range(6):
        env = cocreate_ma.parallel_env(duration_s=60, ball_start="random")
        trajectory = run_session(env, [RandomPlayer(), RandomPlayer()], seed)
        assert not games.detect(trajectory).candidates


def test_unknown_game_name_is_an_error():
    with pytest.raises(KeyError, match="unknown game"):
        games.detect(ch.perform(ch.feint(1), "seat_0"), games=["tag"])

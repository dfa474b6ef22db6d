"""What each named world affords, measured in the real pybullet world.

The afford world must let a closed hand take a lying ball from at least a
fifth of a seat's 25 reach × height grid postures, at the middle and
wherever a dropped ball comes to rest; and scripted pairs must perform each
of the five games there, found by the detectors, in at least 9 of 10 seeds.
"""

from __future__ import annotations

import choreography as ch
import pytest

from cocreate_ma import games
from cocreate_ma.analysis.affordance import affordance_table, rest_points, take_grid
from cocreate_ma.world.config import WORLD_PRESETS, WorldConfig, world_preset

pytestmark = pytest.mark.slow

GAMES = ch.GAMES


def test_the_paper_world_is_the_default_config():
    assert world_preset("paper") == WorldConfig()


def test_in_the_afford_world_a_fifth_of_the_grid_takes_a_lying_ball_everywhere():
    rows = affordance_table(world_preset("afford"))
    assert rows[0]["rest_point"] == "middle"
    for row in rows:
        assert row["seat_0"] >= 5 and row["seat_1"] >= 5, row


def test_every_dropped_ball_rests_within_both_players_reach_in_the_afford_world():
    config = world_preset("afford")
    reach_past_middle = config.reach_max_m - config.seat_distance_m  # hand x at reach 1
    for point in rest_points(config):
        assert abs(point.x_m) < reach_past_middle, point


def test_in_the_paper_world_one_posture_takes_the_ball_from_the_middle():
    config = WorldConfig()
    grid = take_grid(config, 0, (0.0, config.rest_z(0.0)))
    assert grid.sum() == 1 and grid[4, 0]  # reach 0.9, height 0.1


@pytest.mark.parametrize("world", sorted(WORLD_PRESETS))
@pytest.mark.parametrize("game", GAMES)
def test_scripted_pairs_perform_each_game_in_nine_of_ten_seeds(world, game):
    script, start = GAMES[game]
    moves = ch.in_world(script(2), world)
    found = 0
    for seed in range(10):
        trajectory = ch.perform(moves, start, seed=seed, world=world, posture_jitter=0.05)
        detections = games.detect(trajectory, discover_motifs=False).detections
        found += any(d.game == game and d.reciprocated for d in detections)
    assert found >= 9

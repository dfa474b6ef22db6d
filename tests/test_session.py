"""The session loop: one seed, one session; replays; no branching on seats."""

from __future__ import annotations

import numpy as np

import cocreate_ma
from cocreate_ma.session import run_session, spawn_seeds
from partners.baselines import RandomPlayer
from partners.passer import ResponsivePasser
from partners.replay import ReplayPlayer
from partners.roller import Roller


def play(players, seed, seconds=8.0, **env_kwargs):
    env = cocreate_ma.parallel_env(duration_s=seconds, **env_kwargs)
    return run_session(env, players, seed)


def test_same_seed_same_session():
    a = play([RandomPlayer(), ResponsivePasser()], 5)
    b = play([RandomPlayer(), ResponsivePasser()], 5)
    assert a == b
    assert play([RandomPlayer(), ResponsivePasser()], 6) != a


def test_seeds_are_spawned_from_one_seed_sequence():
    env_seed, s0, s1 = spawn_seeds(3)
    assert spawn_seeds(3)[0] == env_seed
    assert s0.spawn_key != s1.spawn_key
    draws = {np.random.default_rng(s).integers(1 << 30) for s in (s0, s1)}
    assert len(draws) == 2


def test_players_can_swap_seats():
    """The loop does not care who sits where: partners play either seat."""
    left = play([ResponsivePasser(), Roller()], 1, ball_start="seat_0")
    right = play([Roller(), ResponsivePasser()], 1, ball_start="seat_1")
    assert len(left) == len(right) == 161


def test_replaying_a_seat_reproduces_the_session(tmp_path):
    original = play([RandomPlayer(), ResponsivePasser()], 11)
    original.save(tmp_path / "run")
    replayed = play([ReplayPlayer(tmp_path / "run", seat=0), ResponsivePasser()], 11)
    for name in ("ball_x_m", "ball_z_m", "holder", "seat1_action_reach", "seat0_action_grasp"):
        np.testing.assert_array_equal(replayed.column(name)[1:], original.column(name)[1:])


def test_progress_bar_does_not_change_the_session():
    env = cocreate_ma.parallel_env(duration_s=2)
    a = run_session(env, [RandomPlayer(), RandomPlayer()], 0, progress=True)
    b = play([RandomPlayer(), RandomPlayer()], 0, seconds=2)
    assert a == b

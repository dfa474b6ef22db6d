"""cocreate_ma.record.measures: entropy in closed form, decisions read from a real record."""

from __future__ import annotations

import itertools
import math

import pytest

from cocreate_ma import scenario
from cocreate_ma.record import measures
from cocreate_ma.session import run_session


@pytest.mark.parametrize(
    ("actions", "bits"),
    [([], 0.0), ([7, 7, 7], 0.0), ([1, 2], 1.0), ([0, 1, 2, 3], 2.0), ([5, 5, 9, 124], 1.5)],
)
def test_action_entropy_in_closed_form(actions, bits):
    assert measures.action_entropy(actions) == pytest.approx(bits, abs=1e-15)
    assert measures.action_entropy(actions, unit="nats") == pytest.approx(
        bits * math.log(2), abs=1e-15
    )


def test_windowed_entropy_drops_the_partial_last_window():
    actions = [0] * 4 + [0, 1, 2, 3] + [9, 9]
    assert measures.windowed_entropy(actions, 4) == [0.0, 2.0]
    assert measures.windowed_entropy(actions[:3], 4) == []


@pytest.mark.slow
def test_decisions_of_the_agent_and_of_a_player_without_a_decided_column():
    spec = scenario.load("robot_robot")
    env = spec.make_env(duration_s=6.0)
    try:
        trajectory = run_session(env, [spec.seats[0].build(), spec.seats[1].build()], 2)
    finally:
        env.close()
    rows, index = measures.decisions(trajectory, 0)
    decided = trajectory.column("seat0_decided")
    assert list(rows) == [i for i, d in enumerate(decided) if d > 0.5]
    assert list(index) == [int(v) for v in trajectory.column("seat0_action_index")[rows]]
    assert 4 <= len(rows) <= 8  # one decision a second, about


@pytest.mark.slow
def test_a_player_without_a_decided_column_decides_at_each_change_of_index():
    from partners.baselines import RandomPlayer

    env = scenario.load("ball_passing").make_env(duration_s=5.0)
    try:
        trajectory = run_session(env, [RandomPlayer(1.0), RandomPlayer(0.5)], 4)
    finally:
        env.close()
    assert "seat0_decided" not in trajectory.table.column_names
    t_s = trajectory.column("t_s")
    for seat, interval_s in ((0, 1.0), (1, 0.5)):
        rows, index = measures.decisions(trajectory, seat)
        # A new action each interval (a repeated draw, 1 in 125, merges with the one before).
        assert len(rows) >= round(5.0 / interval_s) - 1
        # A row holds the action taken one control step (0.05 s) before its time.
        assert all(round((t_s[r] - 0.05) / interval_s, 6).is_integer() for r in rows)
        assert all(a != b for a, b in itertools.pairwise(index))

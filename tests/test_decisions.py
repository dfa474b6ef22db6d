"""Per-decision snapshots: written beside the trajectory, shaped right, changing nothing."""

from __future__ import annotations

import numpy as np
import pyarrow.parquet as pq
import pytest

from cocreate_ma.agent.actions import N_ACTIONS
from cocreate_ma.agent.agent import SNAPSHOT_KEYS
from cocreate_ma.cli import main as cli
from cocreate_ma.record import decisions
from cocreate_ma.record.trajectory import Trajectory

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    """The same 8 s session of paper_condition_2, with and without snapshots."""
    root = tmp_path_factory.mktemp("runs")
    base = ["run", "paper_condition_2", "--seed", "5", "--duration", "8", "--quiet"]
    assert cli.main([*base, "--out", str(root / "with")]) == 0
    assert cli.main([*base, "--out", str(root / "without"), "--no-decisions"]) == 0
    return root / "with", root / "without"


def test_snapshots_change_nothing_in_the_session(runs):
    with_, without = runs
    assert not (without / decisions.DECISIONS_FILE).exists()
    assert Trajectory.load(with_) == Trajectory.load(without)


def test_one_row_per_action_and_decision_with_every_value(runs):
    table = decisions.load(runs[0])
    trajectory = Trajectory.load(runs[0])
    decided = trajectory.column("seat0_decided") > 0.5
    n_decisions = int(decided.sum())
    assert n_decisions >= 8
    assert table.num_rows == n_decisions * N_ACTIONS
    assert set(table.column("seat").to_pylist()) == {0}  # the participant has no snapshot
    assert decisions.rule_names(table) == ["ball", "partner"]
    for key in SNAPSHOT_KEYS:
        for rule in ("partner", "ball"):
            assert table.schema.field(f"{key}_{rule}").type == "float"
    frame = table.to_pandas()
    assert all(sorted(a) == list(range(125)) for _, a in frame.groupby("decision")["action"])
    # The chosen action and its values are the ones the trajectory logged.
    chosen = frame[frame["chosen"]].sort_values("decision")
    assert chosen["action"].tolist() == trajectory.column("seat0_action_index")[decided].tolist()
    assert chosen["step"].tolist() == trajectory.column("step")[decided].tolist()
    for key in ("ruled", "habit", "trust"):
        logged = trajectory.column(f"seat0_{key}_partner")[decided]
        np.testing.assert_allclose(chosen[f"{key}_partner"], logged, rtol=1e-5, atol=1e-30)
    # motiv = ruled * exp(-habit), per rule type, for every action.
    np.testing.assert_allclose(
        frame["motiv_ball"], frame["ruled_ball"] * np.exp(-frame["habit_ball"]), rtol=1e-5
    )
    # The chosen action maximises the summed motivation.
    total = frame["motiv_partner"] + frame["motiv_ball"]
    best = total.groupby(frame["decision"]).transform("max")
    assert (total[frame["chosen"]] >= best[frame["chosen"]] * (1 - 1e-5)).all()


def test_at_picks_the_latest_decision_before_a_time(runs):
    table = decisions.load(runs[0])
    rows = decisions.at(table, 0, 4.5)
    assert rows.num_rows == N_ACTIONS
    assert max(rows.column("t_s").to_pylist()) <= 4.5
    assert min(rows.column("t_s").to_pylist()) > 3.0  # one decision a second
    with pytest.raises(ValueError, match="seat 1 took no decision"):
        decisions.at(table, 1, 4.5)


def test_two_agents_both_recorded_and_a_run_without_file_says_so(tmp_path):
    out = tmp_path / "rr"
    argv = ["run", "robot_robot", "--seed", "1", "--duration", "3", "--quiet", "--out", str(out)]
    assert cli.main(argv) == 0
    table = pq.read_table(out / decisions.DECISIONS_FILE)
    assert set(table.column("seat").to_pylist()) == {0, 1}
    with pytest.raises(FileNotFoundError, match="without snapshots"):
        decisions.load(tmp_path)


def test_run_session_writes_decisions_and_still_calls_on_step(tmp_path, runs):
    from cocreate_ma import scenario
    from cocreate_ma.session import SessionOptions, run_session

    spec = scenario.load("paper_condition_2")
    env = spec.make_env(duration_s=8)
    seen = []
    options = SessionOptions(out_dir=tmp_path, decisions=True, on_step=lambda e: seen.append(1))
    trajectory = run_session(env, spec.make_players(), 5, options)
    env.close()
    assert len(seen) == len(trajectory)  # after the reset and after every step
    assert decisions.load(tmp_path) == decisions.load(runs[0])  # as cocreate run writes it

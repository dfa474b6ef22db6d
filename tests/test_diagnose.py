"""The co-creation funnel: exact ball-in-play time, counts in scripted real sessions, the CLI."""

from __future__ import annotations

import json
import math

import choreography as ch
import numpy as np
import pyarrow as pa
import pytest

from cocreate_ma.analysis import ball_play, diagnose
from cocreate_ma.cli import main as cli
from cocreate_ma.record.trajectory import Trajectory
from cocreate_ma.studies import Job, run_job

DT = 0.05


def _holder_series() -> tuple[np.ndarray, np.ndarray]:
    """30 s at 20 Hz: free 2-12 s (10 s), 15-17 s (2 s), 20-30 s (10 s); held otherwise."""
    t = np.round(np.arange(601) * DT, 10)
    holder = np.zeros(601, dtype=int)
    for start, end in ((2.0, 12.0), (15.0, 17.0), (20.0, 30.0)):
        holder[(t > start + 1e-9) & (t <= end + 1e-9)] = -1
    return t, holder


def test_out_of_play_is_the_time_after_the_first_5_s_of_each_free_stretch():
    t, holder = _holder_series()
    assert ball_play.free_stretches(t, holder) == [(2.0, 12.0), (15.0, 17.0), (20.0, 30.0)]
    w = ball_play.out_of_play_weights(t, holder, 5.0)
    assert w.sum() == pytest.approx(10.0, abs=1e-9)  # 5 s + 0 s + 5 s
    assert np.all(w[t <= 7.0 + 1e-9] == 0) and np.all(w[(t > 7.01) & (t <= 12.0)] > 0)
    assert np.all(w[(t > 12.01) & (t <= 25.0 + 1e-9)] == 0) and np.all(w[t > 25.01] > 0)
    # A stretch that starts at the reset row counts from t = 0, and 5 s need not be whole steps.
    holder[:] = -1
    assert ball_play.free_stretches(t, holder) == [(0.0, 30.0)]
    assert ball_play.out_of_play_weights(t, holder, 4.975).sum() == pytest.approx(25.025, abs=1e-9)


def test_reach_of_each_hand():
    world = ball_play.recorded_world(Trajectory({}, pa.table({"t_s": [0.0]})))
    x = np.array([-0.5, 0.0, 0.5, -0.3])  # seat 1 reaches to -0.1, and grasps 0.13 further
    z = np.full(4, 0.05)
    assert ball_play.reachable(x, z, 0, world).tolist() == [True, True, False, True]
    assert ball_play.reachable(x, z, 1, world).tolist() == [False, True, True, False]
    assert not ball_play.reachable(np.array([0.0]), np.array([1.2]), 0, world)[0]  # too high


def test_possession_is_time_held_and_the_share_of_it_within_the_others_reach():
    t, holder = _holder_series()  # held 0-2, 12-15, 17-20 s
    holder[(t > 12.0 + 1e-9) & (t <= 15.0 + 1e-9)] = 1
    near_0 = np.zeros(len(t), dtype=bool)  # seat 0 reaches the ball from 13.5 s to 14.5 s
    near_0[(t > 13.5 + 1e-9) & (t <= 14.5 + 1e-9)] = True
    near_1 = t > 19.0 + 1e-9  # seat 1 reaches it for the last second seat 0 holds it
    out = ball_play._possession(t, holder, [near_0, near_1], 30.0)
    assert out["seat_0"]["held_s"] == pytest.approx(5.0) and out["seat_1"]["held_s"] == 3.0
    assert out["seat_0"]["held_within_other_reach"] == pytest.approx(1 / 5)
    assert out["seat_1"]["held_within_other_reach"] == pytest.approx(1 / 3)
    assert out["seat_1"]["held_fraction"] == pytest.approx(0.1)
    assert out["seat_0"]["kept_most"] == 0.0
    holder[:] = 1
    kept = ball_play._possession(t, holder, [near_0, near_1], 30.0)
    assert kept["seat_1"]["kept_most"] == 1.0 and kept["seat_0"]["held_within_other_reach"] is None
    # Over sessions, the share within reach is weighted by the time held.
    agg = diagnose.aggregate([{"ball": {"session_s": 30.0, "possession": p}} for p in (out, kept)])
    pooled = agg["pooled"]
    assert pooled["possession.seat_1.held_fraction"] == pytest.approx(33 / 60)
    assert pooled["possession.seat_1.held_within_other_reach"] == pytest.approx(
        (1 + 30 * 1 / 30) / 33
    )
    assert agg["sessions_with"]["ball.possession.seat_1.kept_most"] == 1


def _decisions_table() -> Trajectory:
    n = 6
    column = {
        "t_s": np.arange(n) * 1.0,
        "seat0_decided": [0.0, 1, 1, 1, 1, 1],
        "seat0_action_index": [math.nan, 1, 2, 1, 1, 3],
        "seat0_habit_partner": [math.nan, 0, 0, 0.4, 0.6, 0],
        "seat0_habit_ball": [math.nan, 0, 0, 0.1, 0.1, 0],
    }
    return Trajectory({}, pa.table(column))


def test_phase_1_and_4_from_the_agents_decisions():
    trajectory = _decisions_table()
    rows, idx = diagnose.decisions(trajectory, 0)
    assert rows.tolist() == [1, 2, 3, 4, 5] and idx.tolist() == [1, 2, 1, 1, 3]
    one = diagnose._phase1(idx)
    p = np.array([3, 1, 1]) / 5
    assert one["distinct_actions"] == 3 and one["repeat_previous"] == 1
    assert one["entropy_bits"] == pytest.approx(float(-(p * np.log2(p)).sum()))
    # Action 1's habit rose at decision 3 (0 -> 0.5) and 4 (0.5 -> 0.7); only 4 is left after.
    four = diagnose._phase4(trajectory, 0, rows, idx)
    assert four == {"habit_rises": 2, "changes_after_habituation": 1}
    assert (
        diagnose._phase4(trajectory, 1, *diagnose.decisions(trajectory, 1))["habit_rises"] is None
    )


@pytest.mark.slow
def test_a_drop_left_lying_is_out_of_play_after_5_s():
    """Seat 0 hands the ball over; seat 1 lets it fall and nobody touches it for 12 s."""
    rest = [(12.0, (0.2, 0.5, ch.O), (0.2, 0.5, ch.O))]
    trajectory = ch.perform(ch.hand_over() + rest, "seat_0")
    releases = [e for e in trajectory.events if e.kind == "release"]
    assert [e.seat for e in releases] == [0, 1]
    end = float(trajectory.column("t_s")[-1])
    funnel = diagnose.diagnose(trajectory)
    ball = funnel["ball"]
    free = end - releases[1].t_s + DT  # free from the step that ends with the release
    assert ball["out_of_play_s"] == pytest.approx(free - 5.0, abs=1e-9)
    assert ball["out_of_play_fraction"] == pytest.approx((free - 5.0) / end)
    assert ball["dead_stretches"] == 1 and ball["longest_dead_s"] == pytest.approx(free)
    assert sum(ball["dead_x_hist_s"]) == pytest.approx(free - 5.0)
    assert ball["dead_reachable"]["either"] is not None
    s0, s1 = funnel["seats"]
    assert s0["actions"]["offer"] == 1 and s0["responses"]["take"] >= 1
    assert s1["actions"]["drop"] == 1 and s1["responded"] == 0  # seat 0 never comes for it
    assert funnel["reciprocated"]["any"] == 0


@pytest.mark.slow
def test_passing_back_and_forth_is_offered_taken_repeated_reciprocated_then_changed():
    """Two passing cycles (seat 0 offers first), then seat 0 rolls the ball instead."""
    funnel = diagnose.diagnose(ch.perform(ch.passing(2) + ch.roll(), "seat_0"))
    assert funnel["ball"]["out_of_play_s"] == 0.0 and funnel["ball"]["dead_stretches"] == 0
    for seat in funnel["seats"]:
        assert seat["actions"]["offer"] == 2 and seat["responses"]["take"] >= 2
        assert seat["repeats_after_response"] >= 1 and seat["confirmed"] >= 1
        assert seat["actions"]["drop"] == 0
        assert seat["decisions"] == 0 and seat["habit_rises"] is None  # scripted: no grid
    s0, s1 = funnel["seats"]
    assert s0["actions"]["roll"] == 1 and s0["responses"]["pick_up"] == 1
    assert s0["changes_after_confirmed"] == 1 and s1["changes_after_confirmed"] == 0
    assert funnel["reciprocated"]["passing"] == 1 and funnel["reciprocated"]["any"] == 1
    for seat in ("seat_0", "seat_1"):  # handed over in the middle, carried home
        assert 0.0 < funnel["ball"]["possession"][seat]["held_within_other_reach"] < 1.0


@pytest.mark.slow
def test_a_feint_is_an_offer_the_other_reaches_for_and_does_not_get():
    funnel = diagnose.diagnose(ch.perform(ch.feint(2), "seat_0"))
    s0, s1 = funnel["seats"]
    assert s0["actions"]["offer"] == 2 and s0["responses"]["reach"] == s0["interpretable"]
    assert s0["responses"]["take"] == 0 and s0["confirmed"] >= 1
    assert s1["interpretable"] == 0


def test_aggregate_sums_and_medians_over_sessions():
    a = {"ball": {"out_of_play_s": 2.0, "session_s": 10.0, "dead_x_hist_s": [1.0] + [0.0] * 19}}
    b = {"ball": {"out_of_play_s": 6.0, "session_s": 10.0, "dead_x_hist_s": [0.0] * 19 + [3.0]}}
    agg = diagnose.aggregate([a, b, {"ball": {"out_of_play_s": 0.0, "session_s": 10.0}}])
    assert agg["n"] == 3 and agg["sum"]["ball.out_of_play_s"] == 8.0
    assert agg["median"]["ball.out_of_play_s"] == 2.0
    assert agg["sessions_with"]["ball.out_of_play_s"] == 2
    assert agg["pooled"]["out_of_play_fraction"] == pytest.approx(8 / 30)
    assert agg["pooled"]["dead_x_m"]["q10"] == pytest.approx(-0.95)
    assert agg["pooled"]["dead_x_m"]["q90"] == pytest.approx(0.95)


@pytest.mark.slow
def test_sweep_summaries_carry_the_funnel_of_an_agent_session():
    result = run_job(Job("paper_condition_2", 1, duration_s=12.0))
    funnel = result.diagnose
    agent, partner = funnel["seats"]
    assert agent["decisions"] == 12 == result.actions[0]["decisions"]
    assert agent["distinct_actions"] == result.actions[0]["distinct"]
    assert agent["habit_rises"] is not None and agent["agent_repeats_after_response"] is not None
    assert partner["decisions"] == 0 and partner["habit_rises"] is None
    assert 0.0 <= funnel["ball"]["out_of_play_fraction"] <= 1.0
    json.dumps(funnel, allow_nan=False)


@pytest.mark.slow
def test_diagnose_command_on_a_run_and_on_fresh_sessions(tmp_path, capsys):
    run = tmp_path / "run"
    assert cli.main(["run", "rolling", "--duration", "8", "--out", str(run), "--quiet"]) == 0
    capsys.readouterr()
    assert cli.main(["diagnose", str(run)]) == 0
    text = capsys.readouterr().out
    assert "ball out of play" in text and "interpretable actions" in text and "n = 1" in text
    assert cli.main(["diagnose", str(run / "trajectory.parquet"), str(run), "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["aggregate"]["n"] == 2 and data["sessions"][0] == data["sessions"][1]
    assert data["sources"] == [str(run / "trajectory.parquet"), str(run)]
    argv = ["diagnose", "rolling", "--seeds", "2", "--duration", "3", "--workers", "1"]
    assert cli.main([*argv, "--seat0", "random", "--first-seed", "7"]) == 0
    text = capsys.readouterr().out
    assert "rolling (random vs " in text and "seeds 7-8" in text and "n = 2" in text
    assert "seat 0 holds the ball" in text and "most of the session in" in text
    assert cli.main([*argv[:3], "1", *argv[4:], "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["sources"] == ["seed 0"]
    for bad, words in (
        (["diagnose", "rolling"], "give --seeds"),
        (["diagnose", "rolling", "--seeds", "1", "--seat0", "nobody"], "unknown player"),
        (["diagnose", str(run), "--seat1-param", "x=1"], "needs --seat1"),
        (["diagnose", "rolling", "drop_take", "--seeds", "1"], "exactly one"),
    ):
        assert cli.main(bad) == 2
        assert words in capsys.readouterr().err

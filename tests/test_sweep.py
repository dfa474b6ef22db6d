"""Sweeps: the same results serially, on a process pool and on a Dask cluster."""

from __future__ import annotations

import pytest

from cocreate_ma.studies import study
from cocreate_ma.studies.sweep import Job, run_job, run_jobs

SCENARIO = """
description = "random player and a picker"
duration_s = 6.0
[env]
ball_start = "seat_0"
[seats.seat_0]
player = "random"
[seats.seat_1]
player = "picker"
"""


@pytest.fixture
def jobs(tmp_path):
    path = tmp_path / "quick.toml"
    path.write_text(SCENARIO)
    return [Job(str(path), seed, label="quick/random") for seed in range(3)] + [
        Job(str(path), 0, label="quick/random"),
        Job(str(path), 0, seats=(("waiter", {}), None)),
    ]


@pytest.mark.slow
def test_a_job_summarises_its_session(jobs):
    result = run_job(jobs[0])
    assert result["seed"] == 0 and result["scenario"] == "quick" and result["sim_s"] == 6.0
    assert set(result["games"]) == {"passing", "rolling", "drop_take", "feint", "complementary"}
    assert result["actions"][0]["decisions"] == 6  # the random player acts once a second
    assert result["seats"] == ["random", "picker"]
    funnel = result["diagnose"]  # the co-creation funnel (tests/test_diagnose.py)
    assert funnel["seats"][0]["decisions"] == 6 and funnel["ball"]["session_s"] == 6.0
    assert run_job(jobs[4])["seats"] == ["waiter", "picker"]


@pytest.mark.slow
def test_pool_and_serial_give_identical_results(jobs):
    serial = run_jobs(jobs, workers=1)
    pooled = run_jobs(jobs, workers=2)
    assert serial == pooled
    assert serial[0] == serial[3]  # equal jobs ran twice, and agree


@pytest.mark.slow
def test_dask_gives_identical_results(jobs):
    distributed = pytest.importorskip("distributed")
    with distributed.Client(processes=False, n_workers=1, threads_per_worker=1) as client:
        on_dask = run_jobs(jobs, scheduler=client)
    assert on_dask == run_jobs(jobs, workers=1)


def test_wilson_interval():
    low, high = study.wilson(10, 20)
    assert low < 0.5 < high and round(low, 3) == 0.299 and round(high, 3) == 0.701
    assert study.wilson(0, 20)[0] == 0.0


def test_study_table_counts_reciprocated_sessions():
    results = [
        {
            "label": "passing/random",
            "games": {
                "passing": {"reciprocated": k < 2, "max_cycles": 2},
                "feint": {"reciprocated": False, "max_cycles": 0},
            },
            "actions": [{"distinct": 5.0}, {"distinct": float("nan")}],
        }
        for k in range(4)
    ]
    (row,) = study.tabulate(results)
    assert (row["n"], row["reciprocated"], row["fraction"]) == (4, 2, 0.5)
    assert "| passing | random | 4 | 2 | 0.50 |" in study.markdown([row])
    assert row["second_more_ruled"] == [0, 0] and study.markdown([row]).endswith("| - | - |")


def test_study_table_compares_the_second_cycle_with_the_first():
    diffs = [
        {"ruled_partner_diff": 0.2, "ruled_ball_diff": -0.1, "pred_error_partner_diff": -0.5},
        {"ruled_partner_diff": -0.2, "ruled_ball_diff": None, "pred_error_partner_diff": 0.5},
        None,  # reciprocated, but no agent values
        {"ruled_partner_diff": 1.0, "pred_error_partner_diff": -1.0},  # not reciprocated
    ]
    results = [
        {
            "label": "passing/agent_fast",
            "games": {"passing": {"reciprocated": k < 3, "max_cycles": 2, "second_vs_first": d}},
            "actions": [{"distinct": 5.0}],
        }
        for k, d in enumerate(diffs)
    ]
    (row,) = study.tabulate(results)
    assert row["second_more_ruled"] == [1, 2] and row["second_less_error"] == [1, 2]
    assert study.markdown([row]).endswith("| 1/2 | 1/2 |")

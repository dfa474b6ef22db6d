"""Jobs: a session summarised as a typed result, the same serially, on a pool and on Dask."""

from __future__ import annotations

import json

import pytest

from cocreate_ma.studies import Job, SessionResult, run_job, run_jobs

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
    assert result.seed == 0 and result.scenario == "quick" and result.sim_s == 6.0
    assert set(result.games) == {"passing", "rolling", "drop_take", "feint", "complementary"}
    assert result.actions[0]["decisions"] == 6  # the random player acts once a second
    assert result.actions[0]["distinct_by_s"] == {}  # no checkpoint within 6 s
    assert result.seats == ("random", "picker")
    funnel = result.diagnose  # the co-creation funnel (tests/test_diagnose.py)
    assert funnel["seats"][0]["decisions"] == 6 and funnel["ball"]["session_s"] == 6.0
    assert run_job(jobs[4]).seats == ("waiter", "picker")
    # What results.jsonl holds reads back as the same result.
    assert SessionResult.from_dict(json.loads(json.dumps(result.as_dict()))) == result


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

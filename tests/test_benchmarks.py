"""The benchmark scripts run (small sizes; their timings are not checked here)."""

from __future__ import annotations

import math

import pytest
from helpers import load_benchmark


def test_decision_benchmark_runs_and_agrees_with_naive() -> None:
    bench = load_benchmark("decision")
    row = bench.run(300)
    keys = ("N", "pooled_decision_ms", "update_ms", "observe_ms", "naive_ms", "speedup_vs_naive")
    for key in (*keys, "pooled_max_abs_diff"):
        assert key in row
    # The pooled I of every action, both memories, against scipy.
    assert row["N"] == 300 and row["pooled_max_abs_diff"] < 1e-9 and not row["naive_extrapolated"]
    assert row["compared"].startswith("pooled I, 125 actions")
    # The agent's default memory is timed too, up to its capacity.
    assert row["agent_default"] == "joint" and row["capacity"] == 5000
    assert row["decision_ms"] is not None and math.isfinite(row["decision_ms"])
    # Its indices against a plain dense numpy evaluation, and its time over the memory floor.
    assert row["max_abs_diff"] < 1e-9
    ratio = row["decision_ms"] / row["floor_ms"]
    assert row["floor_ms"] > 0 and row["ratio_to_floor"] == pytest.approx(ratio, rel=0.01)
    assert bench.SIZES == (1000, 2000, 4000, 5000, 10_000, 20_000)


def test_decision_benchmark_extrapolates_above_the_naive_limit() -> None:
    bench = load_benchmark("decision")
    bench.NAIVE_FULL_MAX = 100  # the large-N path, on a small memory
    row = bench.run(150)
    assert row["naive_extrapolated"] and row["pooled_max_abs_diff"] < 1e-9
    assert row["compared"] == "own I, 5 actions, one memory"


def test_growth_exponent_is_the_local_log_log_slope() -> None:
    bench = load_benchmark("decision")
    assert bench.growth_exponent(None, {"N": 1000, "decision_ms": 1.0}) is None
    linear = bench.growth_exponent({"N": 1000, "decision_ms": 1.0}, {"N": 4000, "decision_ms": 4.0})
    quadratic = bench.growth_exponent(
        {"N": 1000, "decision_ms": 1.0}, {"N": 2000, "decision_ms": 4.0}
    )
    assert linear == 1.0 and quadratic == 2.0


@pytest.mark.slow
def test_long_session_benchmark_counts_the_gram_reads_at_their_floor(
    capsys: pytest.CaptureFixture[str],
) -> None:
    bench = load_benchmark("long_session")
    table = bench.floor_table((500, 1000), reps=3)
    assert bench.floor_s(table, 0) == 0.0 and bench.floor_s(table, 1000) == table[1000]
    bench.main(["paper_condition_2", "--minutes", "1", "--every", "1"])
    header, row, done = capsys.readouterr().out.strip().splitlines()
    names = header.split()
    assert names[:6] == [
        "sim_min",
        "cpu_s_this_min",
        "agent_cpu_s_this_min",
        "gram_reads_this_min",
        "floor_s_this_min",
        "rss_mib",
    ]
    values = dict(zip(names, row.split(), strict=False))
    # One decision a second, both rule types, and the observations' evaluate_action.
    assert values["sim_min"] == "1" and int(values["gram_reads_this_min"]) >= 120
    assert 0 < float(values["agent_cpu_s_this_min"]) <= float(values["cpu_s_this_min"])
    assert done.startswith("done: ")

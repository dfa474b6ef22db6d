"""The session benchmark runs and accounts for all of a session's time (not its speed)."""

from __future__ import annotations

import json
import math

import pytest
from helpers import load_benchmark

pytestmark = pytest.mark.slow


def test_quick_mode_prints_one_line_per_scenario_with_shares_that_sum_to_one(
    capsys: pytest.CaptureFixture[str],
) -> None:
    bench = load_benchmark("session")
    bench.main(["--quick"])
    sphere, *rows = [json.loads(line) for line in capsys.readouterr().out.splitlines()]
    assert sphere["scene"] == "resting_sphere" and sphere["resting_sphere_us"] > 0
    assert [r["scenario"] for r in rows] == ["paper_condition_2", "robot_robot"]
    assert rows[0]["seats"] == ["agent", "partner"] and rows[1]["seats"] == ["agent", "agent"]
    for row in rows:
        shares = {k: v for k, v in row.items() if k.endswith("_share")}
        assert set(shares) == {f"{p}_share" for p in bench.PARTS}
        # Disjoint parts: none negative (no time counted twice), together the whole.
        assert all(v >= 0 for v in shares.values()), shares
        assert math.isclose(sum(shares.values()), 1.0, abs_tol=1e-9)
        assert row["physics_share"] > 0 and row["agent_share"] > 0 and row["record_share"] > 0
        assert row["sim_s"] == bench.QUICK_S and row["sim_s_per_wall_s"] > 0
        assert row["env_overhead_ratio"] > 1 and row["physics_us_per_substep"] > 0
        assert row["env_own_to_physics"] == pytest.approx(row["env_overhead_ratio"] - 1)
        ratio = row["physics_us_per_substep"] / sphere["resting_sphere_us"]
        assert math.isclose(row["substep_ratio"], ratio) and "writer" in row["record_includes"]
    assert rows[0]["partner_share"] > 0 and rows[1]["partner_share"] == 0

"""Golden trajectories: refactors must leave whole sessions bitwise identical.

Each case runs a real session (the pybullet world, the bundled players) and
compares a SHA-256 of every recorded column with ``tests/golden/hashes.json``.
A change that is meant to alter behaviour (a new default, cheaper physics)
regenerates the file and says in its commit message why and which columns
moved::

    python tests/test_golden.py --update
"""

from __future__ import annotations

import hashlib
import json
import sys
from pathlib import Path

import numpy as np
import pyarrow as pa
import pytest

from cocreate_ma import scenario
from cocreate_ma.session import run_session

HASHES = Path(__file__).parent / "golden" / "hashes.json"
#: (scenario, seed, simulated seconds): a scripted partner, the naive
#: participant, and two agents.
CASES = (("ball_passing", 3, 40.0), ("paper_condition_2", 5, 60.0), ("robot_robot", 7, 40.0))


def column_hashes(table: pa.Table) -> dict[str, str]:
    """SHA-256 of each column's values (floats by their bytes, others as JSON)."""
    out = {}
    for name in table.column_names:
        col = table.column(name)
        h = hashlib.sha256()
        if pa.types.is_floating(col.type) or pa.types.is_integer(col.type):
            h.update(np.ascontiguousarray(col.to_numpy(zero_copy_only=False)).tobytes())
        else:
            h.update(json.dumps(col.to_pylist(), sort_keys=True).encode())
        out[name] = h.hexdigest()
    return out


def session_hashes(name: str, seed: int, duration_s: float) -> dict[str, str]:
    """The column hashes of one in-memory session."""
    sc = scenario.load(name)
    env = sc.make_env(duration_s=duration_s)
    try:
        traj = run_session(env, sc.make_players(), seed)
    finally:
        env.close()
    return column_hashes(traj.table)


def _key(case: tuple[str, int, float]) -> str:
    return f"{case[0]}/seed{case[1]}/{case[2]:g}s"


@pytest.mark.parametrize("case", CASES, ids=_key)
def test_session_matches_golden(case: tuple[str, int, float]) -> None:
    expected = json.loads(HASHES.read_text())[_key(case)]
    got = session_hashes(*case)
    moved = sorted(k for k in set(expected) | set(got) if expected.get(k) != got.get(k))
    assert not moved, f"{_key(case)}: columns differ from the golden record: {moved}"


if __name__ == "__main__":
    if sys.argv[1:] != ["--update"]:
        sys.exit("usage: python tests/test_golden.py --update")
    HASHES.write_text(
        json.dumps({_key(c): session_hashes(*c) for c in CASES}, indent=1, sort_keys=True) + "\n"
    )
    print(f"wrote {HASHES}")

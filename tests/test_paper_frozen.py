"""The paper's model, frozen: one golden record per condition of the paper.

``paper_condition_1`` to ``paper_condition_4`` are the reference the agent's
extensions are measured against, so their sessions must not move: each
condition runs its first minute at seed 0 (as the ``cocreate`` command runs
it, in a subprocess with the baseline C maths) and every recorded column's
SHA-256 is compared with ``tests/golden/paper.json``. A change that moves
them changes the reference itself: it regenerates the file, and its commit
says why::

    python tests/test_paper_frozen.py --update
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import pytest
from test_golden import column_hashes, run_in_subprocess

pytestmark = pytest.mark.slow

GOLDEN = Path(__file__).parent / "golden" / "paper.json"
CONDITIONS = ("paper_condition_1", "paper_condition_2", "paper_condition_3", "paper_condition_4")
SEED, DURATION_S = 0, 60.0


def _report() -> dict[str, dict[str, str]]:
    from cocreate_ma import scenario
    from cocreate_ma.session import run_session

    out = {}
    for name in CONDITIONS:
        spec = scenario.load(name)
        env = spec.make_env(duration_s=DURATION_S)
        try:
            out[name] = column_hashes(run_session(env, spec.make_players(), SEED).table)
        finally:
            env.close()
    return out


def _run() -> dict[str, dict[str, str]]:
    return run_in_subprocess({}, __file__)


def test_the_papers_conditions_do_not_move() -> None:
    golden, got = json.loads(GOLDEN.read_text()), _run()
    for name in CONDITIONS:
        moved = sorted(
            k for k in set(golden[name]) | set(got[name]) if golden[name].get(k) != got[name].get(k)
        )
        assert not moved, f"{name} seed {SEED}: the paper's model moved in {moved}"


if __name__ == "__main__":
    if sys.argv[1:] == ["--report"]:
        print(json.dumps(_report()))
    elif sys.argv[1:] == ["--update"]:
        GOLDEN.write_text(json.dumps(_run(), indent=1, sort_keys=True) + "\n")
        print(f"wrote {GOLDEN}")
    else:
        sys.exit("usage: python tests/test_paper_frozen.py --update")

"""The fast subset (``-m "not slow"``) stays pure: collecting it imports no pybullet."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

from conftest import BLOCKED

TESTS = Path(__file__).parent


def test_collecting_the_fast_subset_imports_no_pybullet():
    code = (
        "import sys, pytest\n"
        f"rc = pytest.main(['-m', 'not slow', '--collect-only', '-q', '-p', 'no:cacheprovider',"
        f" {str(TESTS)!r}])\n"
        "print('pybullet imported:', 'pybullet' in sys.modules)\n"
        "sys.exit(rc)\n"
    )
    done = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, cwd=TESTS.parent
    )
    assert done.returncode == 0, done.stdout[-3000:] + done.stderr[-3000:]
    assert done.stdout.rstrip().endswith("pybullet imported: False"), done.stdout[-3000:]


def test_the_guard_blocks_pybullet_in_every_process_with_its_path():
    env = {**os.environ, "PYTHONPATH": str(BLOCKED)}
    done = subprocess.run(
        [sys.executable, "-c", "import pybullet"], capture_output=True, text=True, env=env
    )
    assert done.returncode == 1
    assert "pybullet is blocked (COCREATE_BLOCK_PYBULLET=1" in done.stderr

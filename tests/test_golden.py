"""Golden trajectories: the same session, bit for bit, whatever the CPU and its kernels.

Each case runs a real session (the pybullet world, the bundled players) and
compares a SHA-256 of every recorded column with ``tests/golden/hashes.json``.
The sessions run in subprocesses started as the ``cocreate`` command starts
them (the baseline C maths, :mod:`cocreate_ma.fpenv`), once with this CPU's
own kernels and once under each setting that picks other ones: OpenBLAS's
kernels for older CPUs, numpy without its AVX2 and AVX-512 paths, the agent's
numba kernels compiled for other CPUs. A session must give the same bytes
under all of them (:mod:`cocreate_ma.agent.kernels`).

A change that is meant to alter behaviour (a new default, cheaper physics)
regenerates the file and says in its commit message why and which columns
moved::

    python tests/test_golden.py --update
"""

from __future__ import annotations

import hashlib
import json
import os
import subprocess
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pyarrow as pa
import pytest

from cocreate_ma import fpenv

pytestmark = pytest.mark.slow

HASHES = Path(__file__).parent / "golden" / "hashes.json"
#: (scenario, seed, simulated seconds): a scripted partner, the naive
#: participant, and two agents.
CASES = (("ball_passing", 3, 40.0), ("paper_condition_2", 5, 60.0), ("robot_robot", 7, 40.0))
_NO_SIMD = "X86_V3 X86_V4"


def _has_avx2() -> bool:
    from numpy._core._multiarray_umath import __cpu_features__

    return bool(__cpu_features__.get("AVX2"))


#: Environment settings that change which compiled kernels BLAS and numpy use.
SETTINGS: dict[str, dict[str, str]] = {
    "native": {},
    "openblas-Prescott": {"OPENBLAS_CORETYPE": "Prescott"},
    "openblas-Nehalem": {"OPENBLAS_CORETYPE": "Nehalem"},
    "openblas-Sandybridge": {"OPENBLAS_CORETYPE": "Sandybridge"},
    "openblas-Haswell": {"OPENBLAS_CORETYPE": "Haswell"},
    "numpy-no-avx2-avx512": {"NPY_DISABLE_CPU_FEATURES": _NO_SIMD},
    # The agent's kernels compiled for the baseline x86-64 (SSE2) and for AVX2 + FMA.
    "numba-generic": {"NUMBA_CPU_NAME": "generic"},
    "numba-haswell": {"NUMBA_CPU_NAME": "haswell"},
}
#: Settings that need AVX2 on this CPU.
_AVX2_ONLY = ("openblas-Haswell", "numba-haswell")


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
    """The column hashes of one in-memory session, in this process."""
    from cocreate_ma import scenario
    from cocreate_ma.session import run_session

    sc = scenario.load(name)
    env = sc.make_env(duration_s=duration_s)
    try:
        traj = run_session(env, sc.make_players(), seed)
    finally:
        env.close()
    return column_hashes(traj.table)


def _key(case: tuple[str, int, float]) -> str:
    return f"{case[0]}/seed{case[1]}/{case[2]:g}s"


def _report() -> dict[str, object]:
    """Every case's hashes, and the numpy features this process runs with."""
    from numpy._core._multiarray_umath import __cpu_features__

    return {
        "hashes": {_key(c): session_hashes(*c) for c in CASES},
        "numpy_features": {k: bool(__cpu_features__.get(k)) for k in ("X86_V3", "X86_V4")},
        "libm": fpenv.describe(),
    }


def run_in_subprocess(setting: dict[str, str], script: str = __file__) -> dict[str, Any]:
    """``script --report`` (this file's :func:`_report`) from a fresh process.

    It runs with ``setting`` and the baseline C maths, as the ``cocreate``
    command runs; the last line it prints is the report, as JSON.
    """
    env = fpenv.canonical_environ({**os.environ, **setting})
    done = subprocess.run(
        [sys.executable, script, "--report"],
        env=env,
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert done.returncode == 0, done.stderr[-3000:]
    report: dict[str, Any] = json.loads(done.stdout.strip().splitlines()[-1])
    return report


@pytest.mark.parametrize("setting", SETTINGS, ids=str)
def test_sessions_match_golden(setting: str) -> None:
    if setting in _AVX2_ONLY and not _has_avx2():
        pytest.skip("this CPU has no AVX2 to run Haswell kernels")
    report = run_in_subprocess(SETTINGS[setting])
    assert report["libm"] in ("baseline", "not-x86-64-linux")
    if "NPY_DISABLE_CPU_FEATURES" in SETTINGS[setting]:
        # numpy ignores names it does not know without a word: check they took.
        assert report["numpy_features"] == {"X86_V3": False, "X86_V4": False}
    golden = json.loads(HASHES.read_text())
    got = report["hashes"]
    assert isinstance(got, dict)
    for case in CASES:
        expected, mine = golden[_key(case)], got[_key(case)]
        moved = sorted(k for k in set(expected) | set(mine) if expected.get(k) != mine.get(k))
        assert not moved, f"{_key(case)} under {setting}: columns differ from golden: {moved}"


if __name__ == "__main__":
    if sys.argv[1:] == ["--report"]:
        print(json.dumps(_report()))
    elif sys.argv[1:] == ["--update"]:
        hashes = run_in_subprocess({})["hashes"]
        HASHES.write_text(json.dumps(hashes, indent=1, sort_keys=True) + "\n")
        print(f"wrote {HASHES}")
    else:
        sys.exit("usage: python tests/test_golden.py --update")

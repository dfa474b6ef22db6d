"""The baseline C maths: the command starts itself with it, and the record says so."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest
from test_golden import HASHES, column_hashes

from cocreate_ma import fpenv
from cocreate_ma.record.trajectory import Trajectory

COCREATE = Path(sys.executable).parent / "cocreate"
X86_LINUX = sys.platform.startswith("linux") and os.uname().machine == "x86_64"


def test_canonical_environ_adds_the_tunable_once_and_keeps_others() -> None:
    assert fpenv.canonical_environ({})["GLIBC_TUNABLES"] == fpenv.TUNABLE
    merged = fpenv.canonical_environ({"GLIBC_TUNABLES": "glibc.malloc.check=3", "A": "1"})
    assert merged == {"GLIBC_TUNABLES": f"glibc.malloc.check=3:{fpenv.TUNABLE}", "A": "1"}
    assert fpenv.canonical_environ(merged) == merged


def _bare_environ(**extra: str) -> dict[str, str]:
    env = {k: v for k, v in os.environ.items() if k not in ("GLIBC_TUNABLES", fpenv.OPT_OUT)}
    return {**env, **extra}


def _sidecar(run_dir: Path) -> dict[str, object]:
    meta: dict[str, object] = json.loads((run_dir / "trajectory.json").read_text())
    return meta


@pytest.mark.skipif(not X86_LINUX, reason="the tunable is for glibc on x86-64")
def test_a_process_started_without_the_tunable_reports_native() -> None:
    code = "from cocreate_ma import fpenv; print(fpenv.describe(), fpenv.is_canonical())"
    bare = subprocess.run(
        [sys.executable, "-c", code], env=_bare_environ(), capture_output=True, text=True
    )
    assert bare.stdout.split() == ["native", "False"]
    # Setting the variable after the start does not count: glibc read it at the start.
    late = "import os; os.environ['GLIBC_TUNABLES'] = 'glibc.cpu.hwcaps=-FMA,-FMA4'; " + code
    done = subprocess.run(
        [sys.executable, "-c", late], env=_bare_environ(), capture_output=True, text=True
    )
    assert done.stdout.split() == ["native", "False"]
    started = subprocess.run(
        [sys.executable, "-c", code],
        env=fpenv.canonical_environ(_bare_environ()),
        capture_output=True,
        text=True,
    )
    assert started.stdout.split() == ["baseline", "True"]


@pytest.mark.skipif(not X86_LINUX, reason="the tunable is for glibc on x86-64")
@pytest.mark.slow
def test_the_command_restarts_with_baseline_maths_and_gives_the_golden_bytes(
    tmp_path: Path,
) -> None:
    # paper_condition_2 at seed 5 is the golden case whose ball moves
    # otherwise on a CPU with FMA: the command must restart itself.
    out = tmp_path / "run"
    done = subprocess.run(
        [
            *(str(COCREATE), "run", "paper_condition_2", "--seed", "5", "--duration", "60"),
            *("--quiet", "--no-decisions", "--out", str(out)),
        ],
        env=_bare_environ(),
        capture_output=True,
        text=True,
    )
    assert done.returncode == 0, done.stderr
    versions = _sidecar(out)["versions"]
    assert isinstance(versions, dict)
    assert versions["libm"] == "baseline"
    assert len(versions["lock_sha256"]) == 64
    assert versions["commit"] != ""
    golden = json.loads(HASHES.read_text())["paper_condition_2/seed5/60s"]
    assert column_hashes(Trajectory.load(out).table) == golden


@pytest.mark.slow
@pytest.mark.skipif(not X86_LINUX, reason="the tunable is for glibc on x86-64")
def test_the_opt_out_runs_once_in_native_maths(tmp_path: Path) -> None:
    out = tmp_path / "run"
    done = subprocess.run(
        [str(COCREATE), "run", "ball_passing", "--duration", "2", "--quiet", "--out", str(out)],
        env=_bare_environ(**{fpenv.OPT_OUT: "1"}),
        capture_output=True,
        text=True,
    )
    assert done.returncode == 0, done.stderr
    versions = _sidecar(out)["versions"]
    assert isinstance(versions, dict) and versions["libm"] == "native"

"""Studies that survive: results written as they finish, resumed, interrupted, failing sessions.

Real sessions throughout (short ones), on a real process pool, a Dask
cluster and a real ``cocreate`` process that is interrupted mid-study.
"""

from __future__ import annotations

import contextlib
import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from cocreate_ma.cli import main as cli
from cocreate_ma.record.trajectory import Trajectory
from cocreate_ma.studies import results

pytestmark = pytest.mark.slow

SCENARIO = """
description = "random player and a picker"
duration_s = 3.0
[env]
ball_start = "seat_0"
[seats.seat_0]
player = "random"
[seats.seat_1]
player = "picker"
"""

FLAKY = '''
"""A player that fails to start on odd seeds (a crash in one session)."""
from partners.baselines import RandomPlayer


class Flaky(RandomPlayer):
    def reset(self, seed=None):
        if seed is not None and int(seed.entropy) % 2 == 1:
            raise RuntimeError("odd seed, as planned")
        super().reset(seed)
'''


@pytest.fixture(scope="module")
def quick(tmp_path_factory):
    root = tmp_path_factory.mktemp("study")
    path = root / "quick.toml"
    path.write_text(SCENARIO)
    return path


@pytest.fixture(scope="module")
def full(quick):
    """An uninterrupted sweep of 4 sessions on a process pool."""
    out = quick.parent / "full"
    argv = ["sweep", str(quick), "--seeds", "4", "--workers", "2", "--out", str(out), "--quiet"]
    assert cli.main([*argv, "--keep-runs"]) == 0
    return out


def _cut(full: Path, to: Path, keep: int) -> None:
    """A copy of ``full`` as a kill would leave it: ``keep`` lines and half of the next."""
    to.mkdir()
    shutil.copy(full / "study.json", to / "study.json")
    lines = (full / results.RESULTS_FILE).read_text().splitlines(keepends=True)
    (to / results.RESULTS_FILE).write_text("".join(lines[:keep]) + lines[keep][:40])


def _wait_for_a_result(process: subprocess.Popen[str], file: Path, poll_s: float) -> None:
    """Wait (at most 120 s) until the study has kept one result or has ended."""
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and process.poll() is None:
        if file.exists() and file.read_text().count("\n") >= 1:
            break
        time.sleep(poll_s)


def test_each_session_is_a_line_and_the_table_is_written(full, capsys):
    lines = (full / results.RESULTS_FILE).read_text().splitlines()
    assert len(lines) == 4
    assert sorted(json.loads(line)["index"] for line in lines) == [0, 1, 2, 3]
    assert [r.seed for r in results.load(full)] == [0, 1, 2, 3]
    assert "| quick | 4 |" in (full / "table.md").read_text()
    assert "Columns: n = sessions" in (full / "table.md").read_text()
    kept = sorted(p.name for p in (full / "sessions").iterdir())
    assert kept == [f"quick-seed{s}" for s in range(4)]
    assert Trajectory.load(full / "sessions" / "quick-seed2").meta["seed"] == 2


def test_plot_draws_a_study_directory(full, tmp_path, capsys):
    assert cli.main(["plot", str(full), "--out", str(tmp_path)]) == 0
    names = sorted(p.name for p in tmp_path.iterdir())
    assert names == ["emergence.png", "emergence.svg", "entropy.png", "entropy.svg"]


def test_resume_after_a_cut_runs_the_rest_and_equals_the_uninterrupted_run(full, tmp_path):
    cut = tmp_path / "cut"
    _cut(full, cut, keep=2)
    argv = ["sweep", str(full.parent / "quick.toml"), "--seeds", "4", "--workers", "2"]
    assert cli.main([*argv, "--out", str(cut), "--quiet"]) == 2  # refuses without --resume
    assert cli.main([*argv, "--out", str(cut), "--resume", "--quiet"]) == 0
    assert results.load(cut) == results.load(full)
    complete = []
    for line in (cut / results.RESULTS_FILE).read_text().splitlines():
        with contextlib.suppress(json.JSONDecodeError):
            complete.append(json.loads(line))
    assert len(complete) == 4  # only the two missing sessions ran again


def test_resume_on_dask_equals_the_pool(full, tmp_path):
    distributed = pytest.importorskip("distributed")
    cut = tmp_path / "cut"
    _cut(full, cut, keep=1)
    with distributed.LocalCluster(
        n_workers=1, threads_per_worker=1, processes=False, dashboard_address=None
    ) as cluster:
        argv = ["sweep", str(full.parent / "quick.toml"), "--seeds", "4", "--quiet"]
        argv += ["--scheduler", cluster.scheduler_address, "--out", str(cut), "--resume"]
        assert cli.main(argv) == 0
    assert results.load(cut) == results.load(full)


def test_a_different_study_in_the_same_directory_is_refused(full, capsys):
    argv = ["sweep", str(full.parent / "quick.toml"), "--seeds", "4", "--duration", "2"]
    assert cli.main([*argv, "--out", str(full), "--resume"]) == 2
    assert "holds a different study" in capsys.readouterr().err


def test_a_study_grows_by_resuming_with_more_seeds(full, tmp_path):
    grown = tmp_path / "grown"
    shutil.copytree(full, grown)
    argv = ["sweep", str(full.parent / "quick.toml"), "--seeds", "5", "--workers", "1"]
    assert cli.main([*argv, "--out", str(grown), "--resume", "--quiet"]) == 0
    assert results.load(grown)[:4] == results.load(full)
    assert [r.seed for r in results.load(grown)] == [0, 1, 2, 3, 4]
    assert len(json.loads((grown / results.STUDY_FILE).read_text())["jobs"]) == 5


def test_unwritable_out_and_a_missing_plugin_fail_before_any_session(quick, tmp_path, capsys):
    start = time.monotonic()
    assert cli.main(["sweep", str(quick), "--seeds", "2", "--out", "/dev/null/study"]) == 2
    assert "not writable" in capsys.readouterr().err
    out = tmp_path / "plugin"
    argv = ["sweep", str(quick), "--seeds", "50", "--seat", "0=no_such_module_xyz:Player"]
    assert cli.main([*argv, "--out", str(out)]) == 2
    assert "no_such_module_xyz" in capsys.readouterr().err
    assert not (out / results.RESULTS_FILE).exists()
    assert time.monotonic() - start < 10  # not one of the 50 sessions ran


def test_a_failing_session_is_recorded_and_the_others_go_on(quick, tmp_path, monkeypatch, capsys):
    (tmp_path / "flaky.py").write_text(FLAKY)
    monkeypatch.chdir(tmp_path)  # the roster finds plugins in the working directory
    out = tmp_path / "out"
    argv = ["sweep", str(quick), "--seeds", "3", "--seat", "0=flaky:Flaky", "--workers", "1"]
    assert cli.main([*argv, "--out", str(out)]) == 0
    captured = capsys.readouterr()
    assert "seed 1) failed: RuntimeError: odd seed, as planned" in captured.err
    assert "| quick | 2 |" in captured.out
    records = [json.loads(x) for x in (out / results.RESULTS_FILE).read_text().splitlines()]
    errors = [r for r in records if "error" in r]
    assert len(records) == 3 and len(errors) == 1
    assert "odd seed" in errors[0]["traceback"] and errors[0]["index"] == 1
    assert [r.seed for r in results.load(out)] == [0, 2]


CRASHY = '''
"""A player whose process dies on seed 1 (as a crash in C code would)."""
import os

from partners.baselines import RandomPlayer


class Crashy(RandomPlayer):
    def reset(self, seed=None):
        if seed is not None and int(seed.entropy) == 1:
            os._exit(3)
        super().reset(seed)
'''


def test_a_worker_that_dies_fails_only_its_session(quick, tmp_path, monkeypatch, capsys):
    (tmp_path / "crashy.py").write_text(CRASHY)
    monkeypatch.chdir(tmp_path)
    out = tmp_path / "out"
    argv = ["sweep", str(quick), "--seeds", "4", "--seat", "0=crashy:Crashy", "--workers", "2"]
    assert cli.main([*argv, "--out", str(out), "--quiet"]) == 0
    assert "seed 1) failed: BrokenProcessPool" in capsys.readouterr().err
    assert [r.seed for r in results.load(out)] == [0, 2, 3]


def _children(pid: int) -> set[int]:
    found: set[int] = set()
    for task in Path(f"/proc/{pid}/task").glob("*"):
        try:
            kids = (task / "children").read_text().split()
        except OSError:
            continue
        for kid in map(int, kids):
            found |= {kid, *_children(kid)}
    return found


def _alive(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except (OSError, IndexError):
        return False
    return state != "Z"


def _interruptible() -> None:
    """In the child: SIGINT as at a terminal.

    A shell starts background jobs with SIGINT ignored, and Python then never
    raises KeyboardInterrupt; a test run launched that way must still test it.
    """
    signal.signal(signal.SIGINT, signal.SIG_DFL)


@pytest.mark.skipif(not Path("/proc/self/task").exists(), reason="reads /proc")
@pytest.mark.parametrize("signum", [signal.SIGINT, signal.SIGTERM])
def test_a_signal_keeps_finished_sessions_and_leaves_no_worker(signum, tmp_path):
    out = tmp_path / "out"
    argv = [sys.executable, "-m", "cocreate_ma.cli.main", "sweep", "paper_condition_2"]
    argv += ["--seeds", "60", "--duration", "4", "--workers", "2", "--out", str(out)]
    env = {**os.environ, "PYTHONUNBUFFERED": "1"}
    process = subprocess.Popen(
        argv, stderr=subprocess.PIPE, text=True, env=env, preexec_fn=_interruptible
    )
    file = out / results.RESULTS_FILE
    _wait_for_a_result(process, file, poll_s=0.2)
    assert process.poll() is None, process.stderr.read() if process.stderr else ""
    workers = _children(process.pid)
    assert workers  # the pool is running
    process.send_signal(signum)
    _, err = process.communicate(timeout=60)
    assert process.returncode == 130, err
    assert "continue with --resume" in err
    kept = [json.loads(line) for line in file.read_text().splitlines()]
    assert 1 <= len(kept) < 60 and all("result" in r for r in kept)
    time.sleep(0.5)
    assert not [pid for pid in workers if _alive(pid)]


def test_a_study_on_dask_killed_and_resumed_equals_the_pool(full, tmp_path):
    distributed = pytest.importorskip("distributed")
    out = tmp_path / "out"
    argv = [sys.executable, "-m", "cocreate_ma.cli.main", "sweep", str(full.parent / "quick.toml")]
    argv += ["--seeds", "4", "--out", str(out)]
    with distributed.LocalCluster(
        n_workers=1, threads_per_worker=1, processes=False, protocol="tcp",
        dashboard_address=None,
    ) as cluster:  # fmt: skip
        argv += ["--scheduler", cluster.scheduler_address]
        process = subprocess.Popen(
            argv, stderr=subprocess.PIPE, text=True, preexec_fn=_interruptible
        )
        file = out / results.RESULTS_FILE
        _wait_for_a_result(process, file, poll_s=0.1)
        process.send_signal(signal.SIGINT)
        _, err = process.communicate(timeout=60)
        kept = file.read_text().count("\n")
        if process.returncode == 130 and kept < 4:  # interrupted before the last session
            assert "continue with --resume" in err and 1 <= kept < 4
        elif process.returncode == 130:  # after the last session, while it reported
            assert "what was recorded so far is kept" in err
        else:  # it had just finished: nothing to resume, which must work too
            assert process.returncode == 0 and kept == 4, err
        assert subprocess.run([*argv, "--resume", "--quiet"], capture_output=True).returncode == 0
    assert results.load(out) == results.load(full)

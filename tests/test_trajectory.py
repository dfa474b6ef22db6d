"""The trajectory record: exact round trips, incremental writes, crash safety."""

from __future__ import annotations

import json
import math
import os
import signal
import subprocess
import sys
import textwrap

import numpy as np
import pandas as pd
import pyarrow.parquet as pq
import pytest

import cocreate_ma
from cocreate_ma.players.contracts import Decision
from cocreate_ma.record.schema import to_json
from cocreate_ma.record.trajectory import DATA_FILE, META_FILE, PARTS_DIR, Trajectory
from cocreate_ma.record.writer import TrajectoryWriter
from cocreate_ma.session import SessionOptions, run_session
from cocreate_ma.world.events import detect_events
from partners.baselines import RandomPlayer
from partners.passer import ResponsivePasser

pytestmark = pytest.mark.slow


def session(tmp_path=None, seed=0, seconds=6.0):
    env = cocreate_ma.parallel_env(duration_s=seconds, ball_start="seat_0")
    return run_session(
        env,
        [RandomPlayer(), ResponsivePasser()],
        seed,
        SessionOptions(out_dir=tmp_path, meta={"note": "t"}),
    )


def test_saved_trajectory_loads_back_exactly(tmp_path):
    trajectory = session(tmp_path / "run")
    loaded = Trajectory.load(tmp_path / "run")
    assert loaded == trajectory
    assert len(loaded) == 6 * 20 + 1
    assert not (tmp_path / "run" / PARTS_DIR).exists()  # compacted
    meta = json.loads((tmp_path / "run" / META_FILE).read_text())
    assert meta["status"] == "complete" and meta["seed"] == 0 and meta["note"] == "t"
    # Trajectory.save / load round trip too.
    again = Trajectory.load(loaded.save(tmp_path / "copy"))
    assert again == trajectory


def test_pandas_reads_the_file(tmp_path):
    session(tmp_path / "run")
    frame = pd.read_parquet(tmp_path / "run" / DATA_FILE)
    assert len(frame) == 121
    assert {"t_s", "seat0_reach", "seat1_action_grasp", "holder", "events"} <= set(frame.columns)
    assert frame["holder"].iloc[0] == 0
    assert np.isnan(frame["seat0_action_reach"].iloc[0])  # the reset row has no action
    assert frame["seat1_lapse"].notna().iloc[1:].all()  # a declared info field


def test_events_and_states_come_back(tmp_path):
    trajectory = session(tmp_path / "run")
    assert trajectory.events == detect_events(trajectory.states())
    modes = {info.get("mode") for info in trajectory.infos(1)[1:]}
    assert modes <= {"rest", "take", "hold", "offer", "fetch"}


class Crash:
    """A player that fails after some steps."""

    info_fields = ()

    def __init__(self, after: int) -> None:
        self.after = after

    def reset(self, seed=None):
        self.n = 0

    def act(self, observation):
        self.n += 1
        if self.n > self.after:
            raise RuntimeError("player crashed")
        return Decision(np.array([0.5, 0.5, 0.5]))

    def observe(self, step):
        pass


def test_a_crash_keeps_what_was_recorded(tmp_path):
    env = cocreate_ma.parallel_env(duration_s=10)
    with pytest.raises(RuntimeError, match="player crashed"):
        run_session(
            env, [Crash(after=70), RandomPlayer()], 0, SessionOptions(out_dir=tmp_path / "run")
        )
    assert not (tmp_path / "run" / DATA_FILE).exists()
    partial = Trajectory.load(tmp_path / "run")
    assert len(partial) == 71  # the reset row and every completed step
    assert partial.meta["status"] == "aborted" and "player crashed" in partial.meta["reason"]
    assert list(partial.column("step")) == list(range(71))


def test_a_killed_process_leaves_a_readable_file(tmp_path):
    """SIGKILL mid-session: the part files written so far are readable."""
    script = textwrap.dedent(
        f"""
        import os, signal, cocreate_ma
        from cocreate_ma.session import SessionOptions, run_session
        from partners.baselines import RandomPlayer

        class Killer(RandomPlayer):
            def observe(self, step):
                super().observe(step)
                if step.t_s >= 5.02:
                    os.kill(os.getpid(), signal.SIGKILL)

        env = cocreate_ma.parallel_env(duration_s=60)
        options = SessionOptions(out_dir={str(tmp_path / "run")!r})
        run_session(env, [Killer(), RandomPlayer()], 0, options)
        """
    )
    proc = subprocess.run([sys.executable, "-c", script], capture_output=True, timeout=120)
    assert proc.returncode == -signal.SIGKILL
    partial = Trajectory.load(tmp_path / "run")
    # The first part comes after one simulated second; a fast session writes
    # the next about a wall second later, so the kill may come before it.
    assert 20 <= len(partial) <= 101
    assert list(partial.column("step")) == list(range(len(partial)))
    assert json.loads((tmp_path / "run" / META_FILE).read_text())["status"] == "running"
    assert partial.meta["status"] == "interrupted"  # the writer is gone
    assert not any(p.suffix == ".tmp" for p in (tmp_path / "run" / PARTS_DIR).iterdir())
    assert len(pd.read_parquet(tmp_path / "run" / PARTS_DIR)) == len(partial)


def test_loading_nothing_is_a_clear_error(tmp_path):
    with pytest.raises(FileNotFoundError, match="no trajectory"):
        Trajectory.load(tmp_path)


def test_info_values_are_stored_as_json(tmp_path):
    class Chatty(RandomPlayer):
        info_fields = ("score",)

        def act(self, observation):
            d = super().act(observation)
            return Decision(d.action, {"score": np.float32(0.5), "top": np.arange(3), "k": "x"})

    env = cocreate_ma.parallel_env(duration_s=1)
    traj = run_session(env, [Chatty(), RandomPlayer()], 0)
    assert traj.infos(0)[1] == {"score": 0.5, "top": [0, 1, 2], "k": "x"}
    assert traj.column("seat0_score")[1] == 0.5
    assert os.environ.get("COCREATE_NEVER_SET") is None


class BadInfo(Crash):
    """A player whose Decision.info is not a mapping, after some steps."""

    def act(self, observation):
        self.n += 1
        return Decision(np.array([0.5, 0.5, 0.5]), 3 if self.n > self.after else {})


def test_a_bad_row_keeps_the_rows_before_it_and_says_why(tmp_path):
    env = cocreate_ma.parallel_env(duration_s=10)
    with pytest.raises(TypeError):
        run_session(
            env, [BadInfo(after=30), RandomPlayer()], 0, SessionOptions(out_dir=tmp_path / "run")
        )
    partial = Trajectory.load(tmp_path / "run")
    assert partial.meta["status"] == "aborted" and len(partial) == 31


def test_loading_a_named_parquet_file_reads_that_file(tmp_path):
    short, longer = session(tmp_path / "a", seconds=2), session(tmp_path / "b", seconds=3)
    import shutil

    shutil.copy(tmp_path / "b" / DATA_FILE, tmp_path / "a" / "copy.parquet")
    assert len(Trajectory.load(tmp_path / "a" / "copy.parquet")) == len(longer)
    assert Trajectory.load(tmp_path / "a" / DATA_FILE) == short
    with pytest.raises(FileNotFoundError):
        Trajectory.load(tmp_path / "a" / "absent.parquet")


def test_info_fields_may_not_shadow_the_trajectorys_columns():
    class Shadow(RandomPlayer):
        info_fields = ("info",)

    env = cocreate_ma.parallel_env(duration_s=1)
    with pytest.raises(ValueError, match="overwrite the trajectory's own columns"):
        run_session(env, [Shadow(), RandomPlayer()], 0)


def _states(n):
    """``n`` real states of a random session, with its actions."""
    env = cocreate_ma.parallel_env(duration_s=n / 20, ball_start="seat_0")
    env.reset(seed=1)
    rng = np.random.default_rng(1)
    out = [(env.state_now, None)]
    while env.agents:
        actions = rng.uniform(0, 1, (2, 3))
        env.step(dict(zip(env.agents, actions, strict=True)))
        out.append((env.state_now, actions))
    env.close()
    return out


def _parts(directory):
    return sorted((directory / PARTS_DIR).glob("part-*.parquet"))


def test_parts_wait_for_the_wall_clock_but_not_the_first_and_not_beyond_a_size(tmp_path):
    rows = _states(30)
    writer = TrajectoryWriter(
        {}, directory=tmp_path / "fast", flush_every=4, flush_wall_s=3600, max_part_rows=10
    )
    for step, (state, actions) in enumerate(rows):
        writer.append(step, state, actions, ({}, {}), ())
    sizes = [len(pd.read_parquet(p)) for p in _parts(tmp_path / "fast")]
    assert sizes == [4, 10, 10]  # the first at once, then only when too many wait
    # In real time (every wall interval gone by) a part holds flush_every rows.
    writer = TrajectoryWriter({}, directory=tmp_path / "slow", flush_every=4, flush_wall_s=0)
    for step, (state, actions) in enumerate(rows):
        writer.append(step, state, actions, ({}, {}), ())
    assert [len(pd.read_parquet(p)) for p in _parts(tmp_path / "slow")] == [4] * 7


def test_the_final_file_grows_by_row_groups_and_equals_the_rows(tmp_path):
    rows = _states(50)
    memory = TrajectoryWriter({})
    writer = TrajectoryWriter(
        {}, directory=tmp_path / "run", flush_every=4, flush_wall_s=0, row_group_rows=12
    )
    for step, (state, actions) in enumerate(rows):
        for w in (memory, writer):
            w.append(step, state, actions, ({"step": step}, {}), ())
    assert (tmp_path / "run" / (DATA_FILE + ".tmp")).exists()  # row groups written already
    closed = writer.close()
    assert closed == memory.close() and len(closed) == 51
    assert not (tmp_path / "run" / PARTS_DIR).exists()
    assert Trajectory.load(tmp_path / "run") == closed
    assert pq.read_metadata(tmp_path / "run" / DATA_FILE).num_row_groups == 5  # 4 x 12, then 3


def test_an_abort_after_row_groups_keeps_the_parts_and_drops_the_half_file(tmp_path):
    rows = _states(50)
    writer = TrajectoryWriter(
        {}, directory=tmp_path / "run", flush_every=4, flush_wall_s=0, row_group_rows=12
    )
    for step, (state, actions) in enumerate(rows[:40]):
        writer.append(step, state, actions, ({}, {}), ())
    assert (tmp_path / "run" / (DATA_FILE + ".tmp")).exists()
    writer.abort("test")
    assert not (tmp_path / "run" / (DATA_FILE + ".tmp")).exists()
    partial = Trajectory.load(tmp_path / "run")
    assert list(partial.column("step")) == list(range(40))
    assert partial.meta["status"] == "aborted" and partial.meta["rows"] == 40


def test_a_repeated_info_is_written_as_its_own_json():
    nan = float("nan")
    listed = [1.0]
    infos = [
        {"a": 0.0},
        {"a": -0.0},
        {"a": -0.0},
        {"a": 1},
        {"a": 1.0},
        {"a": True},
        {"a": nan},
        {"a": nan},
        {"a": "x"},
        {"a": "x", "b": None},
        {"b": None, "a": "x"},
        {"a": listed},
    ]
    rows = _states(len(infos) + 1)
    writer = TrajectoryWriter({})
    texts = []
    for step, ((state, actions), info) in enumerate(zip(rows, [{}, *infos], strict=False)):
        writer.append(step, state, actions, (info, {}), ())
        texts.append(to_json(info))
    listed.append(2.0)  # changed in place after it was written: the record keeps [1.0]
    writer.append(len(infos) + 1, *rows[-1], ({"a": listed}, {}), ())
    texts.append(to_json({"a": listed}))
    assert writer.close().table.column("seat0_info").to_pylist() == texts


INFOS = [
    {},
    {"score": 0.5, "mode": "x"},
    {"score": -0.0, "count": 3, "flag": True},
    {"score": float("nan"), "count": 2.5},
    {"score": float("inf"), "note": None},
    {"count": 7, "other": [1, 2]},
    {"score": 1e308, "count": -1.5},
]


class Declaring(RandomPlayer):
    """Declares two info fields and says everything a player may say about them."""

    info_fields = ("score", "count")

    def act(self, observation):
        d = super().act(observation)
        self.n = getattr(self, "n", -1) + 1
        return Decision(d.action, dict(INFOS[self.n % len(INFOS)]))


def _same(a, b):
    """Equal, with the same types, NaN equal to NaN and -0.0 apart from 0.0."""
    if isinstance(a, float) and isinstance(b, float):
        return (math.isnan(a) and math.isnan(b)) or (a == b and repr(a) == repr(b))
    if isinstance(a, dict) and isinstance(b, dict):
        return a.keys() == b.keys() and all(_same(a[k], b[k]) for k in a)
    return type(a) is type(b) and a == b


@pytest.mark.parametrize("on_disk", [False, True], ids=["memory", "disk"])
def test_declared_finite_floats_live_in_their_columns_and_infos_come_back_exactly(
    tmp_path, on_disk
):
    env = cocreate_ma.parallel_env(duration_s=1)
    out = tmp_path / "run" if on_disk else None
    traj = run_session(env, [Declaring(), RandomPlayer()], 0, SessionOptions(out_dir=out))
    if on_disk:
        traj = Trajectory.load(out)
    said = [INFOS[i % len(INFOS)] for i in range(len(traj) - 1)]
    assert all(_same(got, want) for got, want in zip(traj.infos(0)[1:], said, strict=True))
    texts = [json.loads(t) for t in traj.column("seat0_info")[1:]]
    # A finite float of a declared key is in its column only; the rest stays in the text.
    assert "score" not in texts[1] and texts[1] == {"mode": "x"}
    assert texts[2] == {"count": 3, "flag": True}  # an int is not a float: kept
    assert "score" in texts[3] and "count" not in texts[3]  # NaN kept, 2.5 moved
    score, count = traj.column("seat0_score"), traj.column("seat0_count")  # row 0: reset
    assert score[3] == 0.0 and math.copysign(1.0, score[3]) < 0  # -0.0 kept as such
    assert math.isnan(count[2]) and count[4] == 2.5  # not said: NaN


def test_a_session_never_imports_pandas(tmp_path):
    """pyarrow's conversions of Python values import pandas: half a second per process."""
    code = textwrap.dedent(
        f"""
        import sys
        from cocreate_ma import scenario
        from cocreate_ma.session import SessionOptions, run_scenario
        from cocreate_ma.record.trajectory import Trajectory
        spec = scenario.load("paper_condition_2")
        options = SessionOptions(out_dir={str(tmp_path / "run")!r}, decisions=True)
        run_scenario(spec, 0, options=options, duration_s=3.0)
        Trajectory.load({str(tmp_path / "run")!r}).infos(0)
        assert "pandas" not in sys.modules, "pandas was imported"
        """
    )
    subprocess.run([sys.executable, "-c", code], check=True, timeout=120)
    assert (tmp_path / "run" / "decisions.parquet").exists()

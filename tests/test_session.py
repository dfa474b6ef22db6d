"""The session loop: one seed, one session; replays; no branching on seats."""

from __future__ import annotations

import json

import numpy as np
import pytest

import cocreate_ma
from cocreate_ma.players.contracts import Decision
from cocreate_ma.record.trajectory import FORMAT_VERSION, Trajectory, TrajectoryError, tables_equal
from cocreate_ma.session import SessionOptions, run_session, spawn_seeds
from partners.baselines import RandomPlayer
from partners.passer import ResponsivePasser
from partners.replay import ReplayPlayer
from partners.roller import Roller

pytestmark = pytest.mark.slow


def play(players, seed, seconds=8.0, **env_kwargs):
    env = cocreate_ma.parallel_env(duration_s=seconds, **env_kwargs)
    return run_session(env, players, seed)


def test_same_seed_same_session():
    a = play([RandomPlayer(), ResponsivePasser()], 5)
    b = play([RandomPlayer(), ResponsivePasser()], 5)
    assert a == b
    assert play([RandomPlayer(), ResponsivePasser()], 6) != a


def test_seeds_are_spawned_from_one_seed_sequence():
    env_seed, s0, s1 = spawn_seeds(3)
    assert spawn_seeds(3)[0] == env_seed
    assert s0.spawn_key != s1.spawn_key
    draws = {np.random.default_rng(s).integers(1 << 30) for s in (s0, s1)}
    assert len(draws) == 2


def test_players_can_swap_seats():
    """The loop does not care who sits where: partners play either seat."""
    left = play([ResponsivePasser(), Roller()], 1, ball_start="seat_0")
    right = play([Roller(), ResponsivePasser()], 1, ball_start="seat_1")
    assert len(left) == len(right) == 161


def test_replaying_a_seat_reproduces_the_session(tmp_path):
    original = play([RandomPlayer(), ResponsivePasser()], 11)
    original.save(tmp_path / "run")
    replayed = play([ReplayPlayer(tmp_path / "run", seat=0), ResponsivePasser()], 11)
    for name in ("ball_x_m", "ball_z_m", "holder", "seat1_action_reach", "seat0_action_grasp"):
        np.testing.assert_array_equal(replayed.column(name)[1:], original.column(name)[1:])


def test_progress_bar_does_not_change_the_session():
    env = cocreate_ma.parallel_env(duration_s=2)
    a = run_session(env, [RandomPlayer(), RandomPlayer()], 0, SessionOptions(progress=True))
    b = play([RandomPlayer(), RandomPlayer()], 0, seconds=2)
    assert a == b


class Person:
    """Stands for a person at a game pad: live, and not reproducible from a seed."""

    info_fields = ()
    live = True

    def __init__(self) -> None:
        self.acted = 0

    def reset(self, seed=None):
        self.rng = np.random.default_rng()  # a person is not seeded

    def act(self, observation):
        self.acted += 1
        return Decision(self.rng.uniform(0, 1, 3), {"pad": "live"})

    def observe(self, step):
        pass


def interrupt_at(step: int):
    calls = [0]

    def on_step(_env):
        calls[0] += 1
        if calls[0] == step + 1:
            raise KeyboardInterrupt

    return on_step


def resuming(out):
    """The options of a session that continues the record in ``out``."""
    return SessionOptions(out_dir=out, resume=True)


def interrupted(env, players, out, at=50):
    """Run a seed-3 session into ``out``, interrupted after ``at`` steps; the record it left."""
    with pytest.raises(KeyboardInterrupt):
        run_session(env, players, 3, SessionOptions(out_dir=out, on_step=interrupt_at(at)))
    return Trajectory.load(out)


def test_resume_in_process_equals_the_uninterrupted_session(tmp_path):
    env = cocreate_ma.parallel_env(duration_s=4)
    recorded = interrupted(env, [RandomPlayer(), ResponsivePasser()], tmp_path / "r")
    assert recorded.meta["status"] == "interrupted"
    resumed = run_session(env, [RandomPlayer(), ResponsivePasser()], 3, resuming(tmp_path / "r"))
    assert resumed == play([RandomPlayer(), ResponsivePasser()], 3, seconds=4)
    assert resumed.meta["resumed"] == [{"after_rows": 51}]  # the interrupt flushed every row


def test_a_replay_that_differs_from_the_record_is_refused(tmp_path, monkeypatch):
    env = cocreate_ma.parallel_env(duration_s=4)
    interrupted(env, [RandomPlayer(), ResponsivePasser()], tmp_path / "r")
    with pytest.raises(TrajectoryError, match="recorded with other players"):
        run_session(env, [RandomPlayer(2.0), ResponsivePasser()], 3, resuming(tmp_path / "r"))
    # Same parameters, but the player's code changed since: caught at its first step.
    monkeypatch.setattr(RandomPlayer, "act", lambda self, obs: Decision(np.full(3, 0.5)))
    with pytest.raises(TrajectoryError, match=r"replayed step 1 differs .* seat0_action"):
        run_session(env, [RandomPlayer(), ResponsivePasser()], 3, resuming(tmp_path / "r"))
    assert len(Trajectory.load(tmp_path / "r")) == 51  # the record is untouched


class Scored(RandomPlayer):
    """A random player that declares a numeric info field."""

    info_fields = ("score",)

    def act(self, observation):
        d = super().act(observation)
        return Decision(d.action, {"score": float(d.action[0]), "note": "n"})


def _old_split(info, fields):
    """How the writer before 6d968fd split an info: every key stayed in the text."""
    values = [v if isinstance(v := info.get(k), float) else float("nan") for k in fields]
    return dict(info), values


def test_a_record_of_the_older_writer_resumes(tmp_path, monkeypatch):
    env = cocreate_ma.parallel_env(duration_s=4)
    with monkeypatch.context() as m:
        m.setattr("cocreate_ma.record.writer.split_info", _old_split)
        recorded = interrupted(env, [Scored(), ResponsivePasser()], tmp_path / "r")
    assert '"score"' in recorded.table.column("seat0_info")[5].as_py()  # the old text
    resumed = run_session(env, [Scored(), ResponsivePasser()], 3, resuming(tmp_path / "r"))
    whole = play([Scored(), ResponsivePasser()], 3, seconds=4)
    assert resumed.infos(0) == whole.infos(0) and resumed.infos(1) == whole.infos(1)
    same = [n for n in whole.table.column_names if not n.endswith("_info")]
    assert tables_equal(resumed.table.select(same), whole.table.select(same))


class NumpyPerson(Person):
    """A live seat whose declared info value is a numpy float (the record reads it as a float)."""

    info_fields = ("score",)

    def act(self, observation):
        d = super().act(observation)
        return Decision(d.action, {"score": np.float64(d.action[0]), "pad": "live"})


def test_a_live_seat_with_numpy_info_resumes(tmp_path):
    env = cocreate_ma.parallel_env(duration_s=4)
    recorded = interrupted(env, [NumpyPerson(), ResponsivePasser()], tmp_path / "r")
    resumed = run_session(env, [NumpyPerson(), ResponsivePasser()], 3, resuming(tmp_path / "r"))
    assert len(resumed) == 81
    assert resumed.infos(0)[: len(recorded)] == recorded.infos(0)


def test_a_live_seat_replays_its_recorded_actions_then_goes_on_live(tmp_path):
    env = cocreate_ma.parallel_env(duration_s=4)
    recorded = interrupted(env, [Person(), ResponsivePasser()], tmp_path / "r")
    person = Person()
    resumed = run_session(env, [person, ResponsivePasser()], 3, resuming(tmp_path / "r"))
    assert person.acted == 80 - (len(recorded) - 1)  # asked only after the recorded steps
    assert tables_equal(resumed.table.slice(0, len(recorded)), recorded.table)
    assert len(resumed) == 81


def test_a_record_of_another_package_version_is_not_resumed(tmp_path):
    env = cocreate_ma.parallel_env(duration_s=4)
    interrupted(env, [RandomPlayer(), ResponsivePasser()], tmp_path / "r")
    sidecar = tmp_path / "r" / "trajectory.json"
    meta = json.loads(sidecar.read_text())
    meta["versions"]["cocreate_ma"] = "0.1.0"
    sidecar.write_text(json.dumps(meta))
    with pytest.raises(
        TrajectoryError, match=r"recorded by cocreate_ma 0\.1\.0, this is .* --force"
    ):
        run_session(env, [RandomPlayer(), ResponsivePasser()], 3, resuming(tmp_path / "r"))


def test_a_record_of_a_newer_format_is_refused_in_one_line(tmp_path):
    env = cocreate_ma.parallel_env(duration_s=2)
    run_session(
        env, [RandomPlayer(), ResponsivePasser()], 3, SessionOptions(out_dir=tmp_path / "r")
    )
    sidecar = tmp_path / "r" / "trajectory.json"
    meta = json.loads(sidecar.read_text())
    assert meta["format"] == FORMAT_VERSION
    meta["format"] = FORMAT_VERSION + 1
    sidecar.write_text(json.dumps(meta))
    with pytest.raises(TrajectoryError, match=r"a record of format 2 .*reads format 1 and older"):
        Trajectory.load(tmp_path / "r")

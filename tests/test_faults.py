"""Fault injection: killed sessions resume exactly, malformed inputs fail in one line.

Real sessions in real processes: a player of the scenario signals its own
``cocreate run`` process at a step drawn from a fixed seed, ``cocreate run
--resume`` continues it, and the result is compared with an uninterrupted
run. Then every malformed input the trust-and-faults issue lists goes
through the CLI (exit 2, one line naming file, key and reason), and unclosed
envs are checked to release their physics clients.
"""

from __future__ import annotations

import gc
import json
import os
import signal
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st

import cocreate_ma
from cocreate_ma import scenario
from cocreate_ma.cli import main as cli
from cocreate_ma.record.trajectory import DATA_FILE, META_FILE, PARTS_DIR, Trajectory, tables_equal

DURATION_S = 10.0
STEPS = round(DURATION_S * 20)

FAULT_PLAYERS = '''
"""A passer that signals its own process at a step named by FAULT_KILL."""
import os
import signal

from partners.passer import ResponsivePasser


class KillingPasser(ResponsivePasser):
    """ResponsivePasser; with FAULT_KILL="SIGNAL:STEP" it sends SIGNAL to itself at STEP."""

    def reset(self, seed=None):
        super().reset(seed)
        self._steps = 0
        name, _, step = os.environ.get("FAULT_KILL", ":0").partition(":")
        self._signal = getattr(signal, name, None)
        self._kill_at = int(step)

    def observe(self, step):
        super().observe(step)
        self._steps += 1
        if self._signal is not None and self._steps == self._kill_at:
            os.kill(os.getpid(), self._signal)
'''

SCENARIO = f"""
description = "the fast agent and a passer that can be told to kill its process"
duration_s = {DURATION_S}
seed = 7
[env]
ball_start = "seat_0"
[seats.seat_0]
player = "cocreation_agent"
params = {{ preset = "fast" }}
[seats.seat_1]
player = "fault_players:KillingPasser"
"""


@pytest.fixture(scope="module")
def lab(tmp_path_factory):
    """A folder with the plugin module and the scenario, and one uninterrupted run."""
    root = tmp_path_factory.mktemp("faults")
    (root / "plugins").mkdir()
    (root / "plugins" / "fault_players.py").write_text(FAULT_PLAYERS)
    (root / "killable.toml").write_text(SCENARIO)
    reference = root / "reference"
    done = cocreate(root, "run", "killable.toml", "--out", str(reference))
    assert done.returncode == 0, done.stderr
    return root, Trajectory.load(reference)


def cocreate(root: Path, *argv: str, kill: str = "") -> subprocess.CompletedProcess[str]:
    env = {k: v for k, v in os.environ.items() if k != "FAULT_KILL"}
    if kill:
        env["FAULT_KILL"] = kill
    command = [sys.executable, "-m", "cocreate_ma.cli.main", *argv, "--quiet"]
    if argv[0] == "run":
        command += ["--plugin-path", str(root / "plugins")]
    return subprocess.run(command, cwd=root, env=env, capture_output=True, text=True, timeout=120)


def steps_to_kill(n: int, seed: int) -> list[int]:
    """``n`` distinct kill steps, drawn from ``seed`` (the same in every CI run)."""
    rng = np.random.default_rng(seed)
    return sorted(int(s) for s in rng.choice(np.arange(2, STEPS - 1), n, replace=False))


@pytest.mark.slow
@pytest.mark.parametrize(
    ("signals", "seed"),
    [(("SIGKILL",), 1), (("SIGTERM",), 2), (("SIGKILL", "SIGTERM"), 3)],
)
def test_a_killed_session_resumes_to_the_uninterrupted_trajectory(lab, signals, seed):
    root, reference = lab
    out = root / f"killed-{seed}"
    for i, (name, step) in enumerate(zip(signals, steps_to_kill(len(signals), seed), strict=True)):
        args = ("run", "killable.toml", "--out", str(out)) + (("--resume",) if i else ())
        killed = cocreate(root, *args, kill=f"{name}:{step}")
        expected_rc = -signal.SIGKILL if name == "SIGKILL" else 130
        assert killed.returncode == expected_rc, killed.stderr
        assert not (out / DATA_FILE).exists()
        assert not [p for p in (out / PARTS_DIR).iterdir() if p.suffix != ".parquet"]
        if not any((out / PARTS_DIR).iterdir()):  # killed before the first flush
            assert name == "SIGKILL" and step < 20
            continue
        partial = Trajectory.load(out)
        assert partial.meta["status"] == "interrupted"  # a SIGKILL's stale "running" too
        assert len(partial) <= step + 1
        assert tables_equal(partial.table, reference.table.slice(0, len(partial)))
    resumed = cocreate(root, "run", "killable.toml", "--out", str(out), "--resume")
    assert resumed.returncode == 0, resumed.stderr
    trajectory = Trajectory.load(out)
    assert trajectory == reference and len(trajectory) == STEPS + 1
    assert trajectory.meta["status"] == "complete"
    assert len(trajectory.meta["resumed"]) == len(signals)
    json.loads((out / META_FILE).read_text(), parse_constant=_refuse)  # strict JSON


def _refuse(name: str) -> None:
    raise AssertionError(f"non-standard JSON constant {name} in a sidecar")


@pytest.mark.slow
def test_resume_refuses_another_session_and_a_complete_one(lab, monkeypatch, capsys):
    root, _ = lab
    out = root / "other"
    killed = cocreate(root, "run", "killable.toml", "--out", str(out), kill="SIGKILL:40")
    assert killed.returncode == -signal.SIGKILL
    monkeypatch.chdir(root)
    monkeypatch.delenv("FAULT_KILL", raising=False)

    def run(*extra: str) -> tuple[int, list[str]]:
        argv = ["run", "killable.toml", "--out", str(out), "--quiet", *extra]
        code = cli.main([*argv, "--plugin-path", str(root / "plugins")])
        return code, capsys.readouterr().err.strip().splitlines()

    code, lines = run("--resume", "--seed", "8")
    assert code == 2 and len(lines) == 1 and "recorded with other seed" in lines[0]
    code, lines = run()
    assert code == 2 and len(lines) == 1 and "--force replaces it" in lines[0]
    assert len(Trajectory.load(out)) > 0  # nothing was deleted
    assert run("--resume")[0] == 0
    code, lines = run("--resume")
    assert code == 2 and len(lines) == 1 and "nothing to resume" in lines[0]
    sys.modules.pop("fault_players", None)


# ---------------------------------------------------------------- malformed input
HEAD = 'description = "d"\nduration_s = 2.0\n'
PICKER = "[seats.seat_1]\nplayer = 'picker'\n"
SEATS = "[seats.seat_0]\nplayer = 'random'\n" + PICKER


def seat0(player: str, params: str = "") -> str:
    extra = f"params = {{ {params} }}\n" if params else ""
    return HEAD + f"[seats.seat_0]\nplayer = '{player}'\n" + extra + PICKER


# (command, file text, the key the one line must name, words of the reason)
MALFORMED = [
    ("validate", seat0("os:system", "command = 'touch PWNED'"), "seats.seat_0.player", "neither"),
    ("validate", seat0("subprocess:Popen", "args = 'touch PWNED'"), "seats.seat_0.player", "no"),
    ("validate", seat0("runpy:run_path", "path_name = 'x.py'"), "seats.seat_0.player", "neither"),
    ("run", seat0("os:system", "command = 'touch PWNED'"), "seats.seat_0.player", "neither"),
    ("validate", HEAD + "[env]\nphysics_hz = 1000000000\n" + SEATS, "env.physics_hz", "range"),
    ("validate", HEAD + "[env]\ngravity_m_s2 = inf\n" + SEATS, "env.gravity_m_s2", "finite"),
    ("validate", HEAD + "[env]\ngravity_m_s2 = 1e9\n" + SEATS, "env.gravity_m_s2", "range"),
    ("validate", HEAD + SEATS + "[meta]\n" + "a." * 3000 + "b = 1\n", "meta.a.a.a", "deeper"),
    ("validate", HEAD + SEATS + "[meta]\nx = " + "[" * 5000 + "]" * 5000 + "\n", "", "deeply"),
    ("validate", seat0("cocreation_agent", "config = 'x'"), "seats.seat_0.params", "AgentConfig"),
    ("run", seat0("cocreation_agent", "config = 'x'"), "seats.seat_0.params", "AgentConfig"),
    ("validate", seat0("cocreation_agent", "gamma = nan"), "seats.seat_0.params.gamma", "finite"),
    ("run", seat0("random", "interval_s = -1"), "seats.seat_0.params", "interval_s"),
    ("validate", seat0("random", "interval_s = -1"), "seats.seat_0.params", "interval_s"),
    ("validate", HEAD + "seed = 18446744073709551616\n" + SEATS, "seed", "range"),
    ("validate", 'description = "d"\nduration_s = 1e9\n' + SEATS, "duration_s", "range"),
    ("validate", 'description = "d"\nduration_s = nan\n' + SEATS, "duration_s", "finite"),
]


@pytest.mark.parametrize(("command", "text", "key", "reason"), MALFORMED)
def test_malformed_scenarios_exit_2_in_one_line(
    tmp_path, monkeypatch, capsys, command, text, key, reason
):
    monkeypatch.chdir(tmp_path)
    path = tmp_path / "bad.toml"
    path.write_text(text)
    argv = [command, str(path)] + (
        ["--out", str(tmp_path / "run"), "--quiet"] if command == "run" else []
    )
    assert cli.main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and "Traceback" not in err, err
    assert str(path) in err and f": {key}" in err and reason in err, err
    assert not (tmp_path / "PWNED").exists() and not (tmp_path / "run").exists()


@pytest.mark.slow
def test_malformed_run_arguments_and_records_exit_2_in_one_line(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "ok.toml").write_text(HEAD + SEATS)
    out = tmp_path / "run"
    assert cli.main(["run", "ok.toml", "--out", str(out), "--quiet", "--no-decisions"]) == 0
    capsys.readouterr()
    data = (out / DATA_FILE).read_bytes()
    truncated = tmp_path / "truncated"
    truncated.mkdir()
    (truncated / DATA_FILE).write_bytes(data[: len(data) // 2])
    broken_sidecar = tmp_path / "sidecar"
    broken_sidecar.mkdir()
    (broken_sidecar / DATA_FILE).write_bytes(data)
    (broken_sidecar / META_FILE).write_text('{"seed": 0, "status": "runn')
    cases = [
        (["run", "ok.toml", "--seed", str(2**64)], "--seed"),
        (["run", "ok.toml", "--seed", "-1"], "--seed"),
        (["run", "ok.toml", "--duration", "1e9"], "--duration"),
        (["run", "ok.toml", "--duration", "nan"], "--duration"),
        (["run", "ok.toml", "--out", str(out)], "--force"),
        (["run", "ok.toml", "--out", str(tmp_path / "none"), "--resume"], "--resume"),
        (["run", "ok.toml", "--out", str(out), "--force", "--resume"], "not allowed with"),
        (["games", str(truncated)], str(truncated / DATA_FILE)),
        (["games", str(truncated / DATA_FILE)], "not a readable Parquet file"),
        (["games", str(broken_sidecar)], "not a JSON sidecar"),
    ]
    for argv, words in cases:
        assert cli.main(argv) == 2, argv
        err = capsys.readouterr().err.strip()
        assert err.count("\n") == 0 and words in err and "Traceback" not in err, (argv, err)
    assert (out / DATA_FILE).read_bytes() == data  # refused, not replaced


def test_validate_lists_every_problem_one_line_each(tmp_path, capsys):
    path = tmp_path / "many.toml"
    path.write_text('description = ""\nduration_s = inf\n[env]\nphysics_hz = 0\n' + SEATS)
    assert cli.main(["validate", str(path)]) == 2
    lines = capsys.readouterr().err.strip().splitlines()
    # A number that is not finite hides nothing else.
    assert [line.split(": ")[3] for line in lines] == [
        "duration_s",
        "description",
        "env.physics_hz",
    ]
    assert "duration_s: must be finite" in lines[0]
    path.write_text('description = ""\nduration_s = -1\n[env]\nphysics_hz = 0\n' + SEATS)
    assert cli.main(["validate", str(path)]) == 2
    lines = capsys.readouterr().err.strip().splitlines()
    assert [line.split(": ")[3] for line in lines] == [
        "description",
        "duration_s",
        "env.physics_hz",
    ]


PLAYER_NAMES = st.sampled_from(
    ["random", "picker", "os:system", "subprocess:Popen", "builtins:print", "nope", "a:b", ""]
)
SCALARS = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True),
    st.integers(min_value=-(2**70), max_value=2**70),
    st.text(max_size=5),
    st.booleans(),
)
VALUES = st.recursive(
    SCALARS,
    lambda inner: (
        st.lists(inner, max_size=3) | st.dictionaries(st.text(max_size=4), inner, max_size=3)
    ),
    max_leaves=12,
)
KEYS = st.sampled_from(
    ["description", "duration_s", "seed", "env", "events", "seats", "meta", "physics_hz", "x"]
)


# Derandomized: CI sees the same examples every run; new ones come from changing the strategies.
@settings(
    max_examples=150,
    deadline=None,
    derandomize=True,
    suppress_health_check=[HealthCheck.too_slow],
)
@given(
    top=st.dictionaries(KEYS, VALUES, max_size=4),
    players=st.tuples(PLAYER_NAMES, PLAYER_NAMES),
    params=st.dictionaries(
        st.sampled_from(["interval_s", "command", "hold_s"]), VALUES, max_size=2
    ),
)
@example(top={"env": {"\n": 0.0}}, players=("random", "random"), params={})  # a key with a newline
def test_fuzzed_scenarios_are_valid_or_one_line_errors(top, players, params):
    """Any data: a Scenario, or ScenarioErrors of one line each; nothing called."""
    data = {
        "description": "fuzz",
        "duration_s": 1.0,
        "seats": {
            "seat_0": {"player": players[0], "params": params},
            "seat_1": {"player": players[1]},
        },
        **top,
    }
    try:
        spec = scenario.parse(data, source="fuzz.toml", scenario_id="fuzz")
    except scenario.ScenarioError as exc:
        assert exc.errors and all(
            e.source == "fuzz.toml" and "\n" not in e.line for e in exc.errors
        ), exc.errors
        return
    assert {s.player for s in spec.seats} <= {"random", "picker"}


VALID_TEXT = HEAD + "seed = 3\n[env]\nball_start = 'seat_0'\n[meta]\nnote = [1, 2.5]\n" + SEATS


@settings(max_examples=100, deadline=None, derandomize=True)
@given(
    edits=st.lists(
        st.tuples(st.integers(0, len(VALID_TEXT)), st.integers(0, 3), st.text(max_size=3)),
        max_size=4,
    )
)
def test_fuzzed_scenario_files_are_valid_or_one_line_errors(tmp_path_factory, edits):
    """A valid file with characters cut and inserted: loads, or one-line errors."""
    text = VALID_TEXT
    for at, cut, insert in edits:
        text = text[:at] + insert + text[at + cut :]
    path = tmp_path_factory.mktemp("fuzz") / "fuzzed.toml"
    path.write_text(text, encoding="utf-8", errors="surrogatepass")
    try:
        scenario.load(path)
    except scenario.ScenarioError as exc:
        assert all(e.source == str(path) and "\n" not in e.line for e in exc.errors), exc.errors


# ---------------------------------------------------------------- the env
@pytest.mark.slow
def test_unclosed_envs_release_their_physics_clients():
    import pybullet

    ids = []
    for seed in range(50):
        env = cocreate_ma.parallel_env(duration_s=1)
        env.reset(seed=seed)
        ids.append(env.world.client.id)
        del env
    gc.collect()
    connected = [i for i in ids if pybullet.getConnectionInfo(physicsClientId=i)["isConnected"]]
    assert connected == []


@pytest.mark.slow
def test_a_bad_action_changes_no_seat_and_the_aec_form_rejects_it_at_once():
    env = cocreate_ma.parallel_env(duration_s=1)
    env.reset(seed=0)
    before = env._targets.copy()
    with pytest.raises(ValueError, match="seat_1 must be finite"):
        env.step({"seat_0": [0.9, 0.9, 0.9], "seat_1": [float("nan"), 0.5, 0.5]})
    np.testing.assert_array_equal(env._targets, before)
    env.close()
    aec = cocreate_ma.env(duration_s=1)
    aec.reset(seed=0)
    assert aec.agent_selection == "seat_0"
    with pytest.raises(ValueError, match="seat_0 must be finite"):
        aec.step(np.array([np.nan, 0.5, 0.5]))
    assert aec.agent_selection == "seat_0"  # the bad action was not taken
    aec.step(np.array([0.5, 0.5, 0.5]))
    with pytest.raises(ValueError, match="shape"):
        aec.step(np.zeros(2))
    aec.step(np.array([0.5, 0.5, 0.5]))
    assert aec.agent_selection == "seat_0"
    aec.close()


@pytest.mark.slow
@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"physics_hz": 10**9}, "at most 500"),
        ({"gravity_m_s2": float("nan")}, "gravity_m_s2 must be finite"),
        ({"restitution": float("inf")}, "restitution must be finite"),
        ({"physics_hz": 240.0}, "physics_hz must be an integer"),
    ],
)
def test_the_env_refuses_worlds_that_would_hang_or_compute_nan(kwargs, match):
    with pytest.raises(ValueError, match=match):
        cocreate_ma.parallel_env(**kwargs)

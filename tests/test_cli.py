"""The `cocreate` command: runs, listings, and one-line errors with exit code 2."""

from __future__ import annotations

import json
import shutil
import subprocess
import sys

import pandas as pd
import pytest

from cocreate_ma.cli import main as cli
from cocreate_ma.record.trajectory import Trajectory
from cocreate_ma.studies import results

pytestmark = pytest.mark.slow

SCENARIO = """
description = "random player and a picker"
duration_s = 4.0
[env]
ball_start = "seat_1"
[seats.seat_0]
player = "random"
[seats.seat_1]
player = "picker"
"""


@pytest.fixture
def scenario_file(tmp_path):
    path = tmp_path / "quick.toml"
    path.write_text(SCENARIO)
    return path


def test_run_writes_a_trajectory_pandas_reads(scenario_file, tmp_path, capsys):
    out = tmp_path / "run"
    assert cli.main(["run", str(scenario_file), "--seed", "2", "--out", str(out), "--quiet"]) == 0
    printed = capsys.readouterr().out
    assert "quick seed 2: 80 steps" in printed and "trajectory:" in printed
    frame = pd.read_parquet(out / "trajectory.parquet")
    assert len(frame) == 81
    summary = json.loads((out / "summary.json").read_text())
    assert summary["seed"] == 2 and summary["steps"] == 80
    meta = Trajectory.load(out).meta
    assert meta["scenario"]["id"] == "quick" and meta["versions"]["pybullet"] == "3.2.7"
    assert meta["env"]["world"]["physics_hz"] == 240
    assert meta["players"][1]["class"] == "partners.picker:Picker"


def test_same_seed_reproduces_the_run(scenario_file, tmp_path):
    for name in ("a", "b"):
        cli.main(["run", str(scenario_file), "--out", str(tmp_path / name), "--quiet"])
    assert Trajectory.load(tmp_path / "a") == Trajectory.load(tmp_path / "b")


def test_duration_and_video(scenario_file, tmp_path):
    out = tmp_path / "v"
    code = cli.main(
        ["run", str(scenario_file), "--duration", "1.5", "--video", "--out", str(out), "--quiet"]
    )
    assert code == 0
    assert len(Trajectory.load(out)) == 31
    gif = (out / "video.gif").read_bytes()
    assert gif[:6] in (b"GIF87a", b"GIF89a")


def test_listings_are_one_line_each_name_first(capsys):
    assert cli.main(["players"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert any(
        line.startswith("responsive_passer  partners.passer:ResponsivePasser") for line in lines
    )
    assert cli.main(["scenarios"]) == 0
    names = [line.split()[0] for line in capsys.readouterr().out.splitlines()]
    assert "ball_passing" in names and "paper_condition_4" in names


def test_validate(scenario_file, tmp_path, capsys):
    assert cli.main(["validate", str(scenario_file)]) == 0
    assert capsys.readouterr().out.startswith("ok: quick:")
    bad = tmp_path / "bad.toml"
    bad.write_text(SCENARIO.replace("picker", "pickr"))
    assert cli.main(["validate", str(bad)]) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and "seats.seat_1.player" in err and "did you mean 'picker'" in err


@pytest.mark.parametrize(
    ("argv", "words"),
    [
        (["run", "no_such_scenario"], "unknown scenario"),
        (["run", "/nowhere/x.toml"], "no such scenario file"),
        (["run", "SCEN", "--seed", "-1"], "--seed must be >= 0"),
        (["run", "SCEN", "--duration", "0"], "--duration must be a finite number"),
        (["run", "SCEN", "--duration", "0.01"], "--duration must be a finite number"),
        (["run", "SCEN", "--duration", "inf"], "--duration must be a finite number"),
        (["run", "SCEN", "--out", "/dev/null/sub"], "Not a directory"),
        (["study", "emergence", "--first-seed", "-1"], "--first-seed: seeds must lie in [0, "),
        (["sweep", "ball_passing", "--first-seed", str(2**64), "--seeds", "1"], "must lie in [0, "),
        (["study", "emergence", "--workers", "0"], "--workers must be >= 1"),
        (["study", "emergence", "--out", "/dev/null/study"], "not writable"),
        (["study", "no_such_study"], "unknown study"),
        (["study", "paper", "--cells", "2 fats"], "did you mean '2 fast'"),
        (["run", "SCEN", "--seed", "many"], "invalid int value"),
        (["run", "SCEN", "--colour"], "unrecognized arguments"),
        (["dance"], "invalid choice"),
        ([], "required"),
        (["validate"], "required"),
    ],
)
def test_user_mistakes_give_one_line_and_exit_2(argv, words, scenario_file, capsys):
    argv = [str(scenario_file) if a == "SCEN" else a for a in argv]
    assert cli.main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert words in err and err.count("\n") == 0 and "Traceback" not in err


def test_installed_command_runs(tmp_path, scenario_file):
    exe = shutil.which("cocreate") or str(
        __import__("pathlib").Path(sys.executable).with_name("cocreate")
    )
    proc = subprocess.run(
        [exe, "validate", str(tmp_path / "missing.toml")],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert proc.returncode == 2 and "Traceback" not in proc.stderr
    proc = subprocess.run(
        [exe, "run", str(scenario_file), "--out", str(tmp_path / "r"), "--duration", "1"],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert proc.returncode == 0, proc.stderr


def test_games_command_prints_a_table_and_json(tmp_path, capsys):
    import choreography as ch

    trajectory = ch.perform(ch.passing(2), "seat_0")
    trajectory.save(tmp_path / "run")
    assert cli.main(["games", str(tmp_path / "run")]) == 0
    table = capsys.readouterr().out
    assert "passing" in table and "yes" in table
    assert cli.main(["games", str(tmp_path / "run" / "trajectory.parquet"), "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["detections"][0]["game"] == "passing" and data["detections"][0]["cycles"] == 2
    assert cli.main(["games", str(tmp_path / "nothing")]) == 2
    assert "no trajectory" in capsys.readouterr().err


def test_run_prints_the_games(scenario_file, tmp_path, capsys):
    cli.main(["run", str(scenario_file), "--out", str(tmp_path / "r"), "--quiet"])
    out = capsys.readouterr().out
    assert "games:" in out or "game " in out
    summary = json.loads((tmp_path / "r" / "summary.json").read_text())
    assert "detections" in summary["games"]


def test_the_emergence_study_prints_the_table(tmp_path, capsys):
    out = tmp_path / "study"
    argv = ["study", "emergence", "--seeds", "2", "--duration", "4", "--cells", "passing/random"]
    assert cli.main([*argv, "--workers", "1", "--quiet", "--out", str(out)]) == 0
    table = capsys.readouterr().out
    assert "| passing/random | 2 | passing | 0/2 [0.00-0.66] |" in table
    assert "mean max cycles: its longest run per session" in table  # the legend
    assert [r.seed for r in results.load(out)] == [0, 1]
    assert json.loads((out / "table.json").read_text())[0]["n"] == 2
    assert cli.main(["study", "emergence", "--cells", "tag/random"]) == 2
    assert "no cell 'tag/random'" in capsys.readouterr().err


def test_agent_keywords_reach_every_agent_condition(tmp_path, capsys):
    out = tmp_path / "study"
    argv = ["study", "emergence", "--seeds", "1", "--duration", "3", "--cells"]
    argv += ["passing/agent_fast", "passing/no_habituation", "passing/random", "--workers", "1"]
    argv += ["--agent", "memory=pooled", "--agent", "beta=0.25", "--quiet"]
    assert cli.main([*argv, "--out", str(out)]) == 0
    assert "--agent memory=pooled --agent beta=0.25" in (out / "report.md").read_text()
    params = {s.label: s.seat_params[0] for s in results.load(out)}
    keywords = {"memory": "pooled", "beta": 0.25}
    assert params["passing/agent_fast"] == {"preset": "fast", **keywords}
    assert params["passing/no_habituation"] == keywords
    assert params["passing/random"] == {}
    for bad, message in (
        ("pool_info", "expected KEY=VALUE"),
        ("telepathy=1", "telepathy"),
        ("action_bandwidth=-1", "action_bandwidth must be"),
        ("pool_info=true", "applies to the pooled memory only"),
        ("preset=slow", "the conditions set the preset"),
    ):
        assert cli.main(["study", "exploration", "--seeds", "1", "--agent", bad]) == 2
        assert message in capsys.readouterr().err

"""Every command that reads a record, given the wrong file or a failing plugin: one line."""

from __future__ import annotations

import json
import sys
import textwrap

import pytest

from cocreate_ma import games
from cocreate_ma.cli import main as cli
from cocreate_ma.record.trajectory import Trajectory

pytestmark = pytest.mark.slow

RAISING = '''
"""A detector with a bug of its own."""
NAME = "buggy"


def detect(trajectory):
    raise RuntimeError("my detector is unfinished")
'''


@pytest.fixture(scope="module")
def recorded(tmp_path_factory):
    out = tmp_path_factory.mktemp("rec") / "run"
    assert cli.main(["run", "ball_passing", "--duration", "4", "--quiet", "--out", str(out)]) == 0
    return out


@pytest.fixture(autouse=True)
def _clean_detectors(detectors_restored):
    """``--detector`` registers its plugin in this process; each test starts clean."""


@pytest.fixture
def buggy_plugin(tmp_path, monkeypatch):
    (tmp_path / "buggy.py").write_text(textwrap.dedent(RAISING))
    monkeypatch.chdir(tmp_path)
    yield
    sys.modules.pop("buggy", None)
    games.DETECTORS.pop("buggy", None)


@pytest.mark.parametrize(
    "argv",
    [
        ["games"],
        ["diagnose"],
        ["plot"],
        ["replay", "--video", "{tmp}/x.gif"],
    ],
    ids=lambda a: a[0],
)
def test_a_decisions_file_given_as_a_trajectory_is_one_line(recorded, tmp_path, capsys, argv):
    wrong = str(recorded / "decisions.parquet")
    args = [a.replace("{tmp}", str(tmp_path)) for a in argv]
    args = [args[0], wrong, *args[1:]]
    assert cli.main(args) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1, err
    assert "decisions.parquet: not a trajectory (a run's per-decision snapshots)" in err


@pytest.mark.parametrize(
    ("argv", "words"),
    [
        (["study", "{run}/decisions.parquet"], "not UTF-8 text: expected a study file"),
        (["study", "{run}/trajectory.parquet"], "not UTF-8 text: expected a study file"),
        (["study", "{scenarios}/ball_passing.toml"], "a scenario file, not a study"),
        (["sweep", "{run}/decisions.parquet", "--seeds", "1"], "not UTF-8 text"),
        (["validate", "{run}/decisions.parquet"], "not UTF-8 text"),
    ],
    ids=lambda a: a[0] if isinstance(a, list) else "",
)
def test_the_wrong_kind_of_file_for_a_study_is_one_line(recorded, capsys, argv, words):
    from cocreate_ma import scenario

    scenarios = scenario.find("ball_passing").parent
    args = [a.format(run=recorded, scenarios=scenarios) for a in argv]
    assert cli.main(args) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and words in err, err


def test_an_attribute_that_is_no_detector_is_reported_not_raised(recorded, capsys):
    assert cli.main(["games", str(recorded), "--detector", "os:system"]) == 0
    out = capsys.readouterr().out
    (line,) = [x for x in out.splitlines() if x.startswith("skipped: ")]
    assert "detector 'os:system'" in line and "TypeError" in line


def test_a_raising_plugin_detector_is_one_line_of_the_table(buggy_plugin, recorded, capsys):
    assert cli.main(["games", str(recorded), "--detector", "buggy:detect"]) == 0
    out = capsys.readouterr().out
    (line,) = [x for x in out.splitlines() if x.startswith("skipped: ")]
    assert "detector 'buggy' (buggy:detect) failed: RuntimeError: my detector is unfinished" in line


def _raises(trajectory):
    raise RuntimeError("my detector is unfinished")


def test_a_raising_detector_is_contained_and_the_record_kept(tmp_path, capsys):
    out = tmp_path / "r"
    argv = ["run", "ball_passing", "--duration", "2", "--quiet", "--out", str(out)]
    games.register("buggy", _raises)
    try:
        assert cli.main(argv) == 0
    finally:
        games.DETECTORS.pop("buggy", None)
    printed = [x for x in capsys.readouterr().out.splitlines() if x.startswith("skipped: ")]
    assert len(printed) == 1 and "my detector is unfinished" in printed[0]
    summary = json.loads((out / "summary.json").read_text())
    (skipped,) = summary["games"]["skipped_detectors"]
    assert "detector 'buggy'" in skipped and "RuntimeError" in skipped
    assert (out / "trajectory.parquet").exists()


def test_a_detector_returning_no_list_is_reported(recorded, capsys):
    games.register("counts", lambda trajectory: 3)
    try:
        catalogue = games.detect(Trajectory.load(recorded))
    finally:
        games.DETECTORS.pop("counts", None)
    (line,) = catalogue.skipped
    assert "detector 'counts'" in line and "returned int, not a list of Detection" in line


def test_plot_at_a_time_after_the_end_is_one_line(recorded, tmp_path, capsys):
    assert cli.main(["plot", str(recorded), "--at", "9999", "--out", str(tmp_path)]) == 2
    err = capsys.readouterr().err.strip()
    assert err.endswith("--at 9999: after the session's end (4 s)"), err


WRONG_SIGNATURES = """
import numpy as np

from cocreate_ma.players import Decision


class NoSeed:
    def reset(self):
        pass

    def act(self, observation):
        return Decision(np.full(3, 0.5))

    def observe(self, step):
        pass


class ActTwice:
    def reset(self, seed=None):
        pass

    def act(self, observation, other):
        return Decision(np.full(3, 0.5))

    def observe(self, step):
        pass
"""


@pytest.mark.parametrize(
    ("cls", "message"),
    [
        ("NoSeed", "its reset(self) cannot be called as reset(seed)"),
        ("ActTwice", "its act(self, observation, other) cannot be called as act(observation)"),
    ],
)
def test_validate_names_a_method_of_the_wrong_signature(
    tmp_path, monkeypatch, capsys, cls, message
):
    (tmp_path / "wrongsig.py").write_text(WRONG_SIGNATURES)
    monkeypatch.chdir(tmp_path)
    (tmp_path / "s.toml").write_text(
        f'[seats.seat_0]\nplayer = "wrongsig:{cls}"\n[seats.seat_1]\nplayer = "random"\n'
    )
    try:
        assert cli.main(["validate", str(tmp_path / "s.toml")]) != 0
    finally:
        sys.modules.pop("wrongsig", None)
    err = capsys.readouterr().err
    assert message in err, err


def test_check_player_names_a_method_of_the_wrong_signature(tmp_path, monkeypatch):
    from cocreate_ma.testing import check_player

    (tmp_path / "wrongsig.py").write_text(WRONG_SIGNATURES)
    monkeypatch.syspath_prepend(str(tmp_path))
    import wrongsig

    try:
        with pytest.raises(
            AssertionError, match=r"its reset\(\) cannot be called as reset\(seed\)"
        ):
            check_player(wrongsig.NoSeed)
    finally:
        sys.modules.pop("wrongsig", None)


RELAY = '''
"""Relay: passing under another name."""
import dataclasses

from cocreate_ma.games import passing

NAME = "relay"


def detect(trajectory):
    return [dataclasses.replace(d, game=NAME) for d in passing.detect(trajectory)]
'''


@pytest.mark.parametrize("command", ["diagnose", "plot"])
def test_diagnose_and_plot_take_a_detector_plugin(recorded, tmp_path, monkeypatch, capsys, command):
    (tmp_path / "relaygames.py").write_text(textwrap.dedent(RELAY))
    monkeypatch.chdir(tmp_path)
    try:
        argv = [command, str(recorded), "--detector", "relaygames:detect"]
        if command == "diagnose":
            assert cli.main([*argv, "--json"]) == 0
            funnel = json.loads(capsys.readouterr().out)
            text = json.dumps(funnel)
            assert '"relay"' in text
        else:
            assert cli.main([*argv, "--out", str(tmp_path / "figs")]) == 0
        assert "relay" in games.DETECTORS
        assert cli.main([command, str(recorded), "--detector", "relaygames:nope"]) == 2
        assert "has no attribute 'nope'" in capsys.readouterr().err
    finally:
        sys.modules.pop("relaygames", None)


BOOM = """
class Boom:
    def reset(self, seed=None):
        pass

    def act(self, observation):
        raise RuntimeError("boom")

    def observe(self, step):
        pass
"""


def test_a_sweep_whose_sessions_all_fail_exits_non_zero(tmp_path, monkeypatch, capsys):
    (tmp_path / "boomplayer.py").write_text(textwrap.dedent(BOOM))
    monkeypatch.chdir(tmp_path)
    argv = ["sweep", "ball_passing", "--seeds", "2", "--duration", "2", "--quiet", "--workers", "1"]
    try:
        assert cli.main([*argv, "--seat", "1=boomplayer:Boom"]) == 2
    finally:
        sys.modules.pop("boomplayer", None)
    err = capsys.readouterr().err
    assert "every session failed (2 of 2): nothing to report" in err


def test_the_sweep_table_ends_with_the_diagnose_command(capsys):
    argv = ["sweep", "ball_passing", "--seeds", "1", "--duration", "2", "--quiet", "--workers", "1"]
    assert cli.main(argv) == 0
    out = capsys.readouterr().out.rstrip()
    assert out.endswith("cocreate diagnose ball_passing --seeds 1 --first-seed 0 --duration 2")

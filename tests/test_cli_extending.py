"""The CLI for people who extend it: detector plugins, --list, the legend, plain text, pipes."""

from __future__ import annotations

import json
import re
import subprocess
import sys
import textwrap

import pytest

from cocreate_ma import games
from cocreate_ma.cli import main as cli
from cocreate_ma.testing import CLOSED, OPEN, perform, swap_seats

PLUGIN = '''
"""Relay: passing, under another name (a detector written outside the package)."""
import dataclasses

from cocreate_ma.games import passing

NAME = "relay"


def detect(trajectory):
    return [dataclasses.replace(d, game=NAME) for d in passing.detect(trajectory)]
'''


def passing_script(k):
    half = [
        (1.0, (0.9, 0.5, CLOSED), (0.9, 0.5, CLOSED)),
        (0.4, (0.9, 0.5, OPEN), (0.9, 0.5, CLOSED)),
        (1.0, (0.2, 0.5, OPEN), (0.2, 0.5, CLOSED)),
    ]
    return (half + swap_seats(half)) * k


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    path = tmp_path_factory.mktemp("run")
    perform(passing_script(2)).save(path)
    return path


@pytest.fixture
def own_folder(tmp_path, monkeypatch):
    """A working directory with a detector module in it, as a researcher has."""
    (tmp_path / "mygames.py").write_text(textwrap.dedent(PLUGIN))
    monkeypatch.chdir(tmp_path)
    yield tmp_path
    sys.modules.pop("mygames", None)
    games.DETECTORS.pop("relay", None)


@pytest.fixture
def broken_entry_point(tmp_path, monkeypatch):
    """An installed package whose `cocreate_ma.games` entry point cannot be imported."""
    dist = tmp_path / "site" / "lab_games-0.1.dist-info"
    dist.mkdir(parents=True)
    (dist / "METADATA").write_text("Metadata-Version: 2.1\nName: lab-games\nVersion: 0.1\n")
    (dist / "entry_points.txt").write_text("[cocreate_ma.games]\ntag = no_such_lab_module:detect\n")
    monkeypatch.syspath_prepend(str(tmp_path / "site"))


def test_list_needs_no_trajectory(capsys):
    assert cli.main(["games", "--list"]) == 0
    names = [line.split()[0] for line in capsys.readouterr().out.splitlines()]
    assert names == list(games.DETECTORS)


def test_games_without_a_trajectory_says_what_to_give(capsys):
    assert cli.main(["games"]) == 2
    assert "give a trajectory" in capsys.readouterr().err


@pytest.mark.slow
def test_a_detector_from_the_working_directory(own_folder, run_dir, capsys):
    assert cli.main(["games", str(run_dir), "--detector", "mygames:detect", "--list"]) == 0
    assert "relay  mygames:detect  Relay: passing, under another name" in capsys.readouterr().out
    assert cli.main(["games", str(run_dir), "--detector", "mygames:detect", "--json"]) == 0
    found = json.loads(capsys.readouterr().out)["detections"]
    assert sorted((d["game"], d["cycles"]) for d in found) == [("passing", 2), ("relay", 2)]


@pytest.mark.slow
def test_a_detector_from_a_plugin_path(tmp_path, run_dir, capsys, monkeypatch):
    elsewhere = tmp_path / "lab"
    elsewhere.mkdir()
    (elsewhere / "labgames.py").write_text(textwrap.dedent(PLUGIN))
    monkeypatch.chdir(tmp_path)
    try:
        argv = ["games", str(run_dir), "--detector", "labgames:detect", "--json"]
        assert cli.main(argv) == 2
        assert "No module named 'labgames'" in capsys.readouterr().err
        assert cli.main([*argv, "--plugin-path", str(elsewhere)]) == 0
        found = json.loads(capsys.readouterr().out)["detections"]
        assert "relay" in {d["game"] for d in found}
    finally:
        sys.modules.pop("labgames", None)
        games.DETECTORS.pop("relay", None)


@pytest.mark.slow
@pytest.mark.parametrize(
    ("target", "message"),
    [
        (
            "nosuch_mod:detect",
            r"detector 'nosuch_mod:detect' \(module:attr, looked up on .*\) "
            r"failed to import: ModuleNotFoundError: No module named 'nosuch_mod'",
        ),
        (
            "mygames:nope",
            r"detector 'mygames:nope': module 'mygames' \(.*mygames.py\) has no "
            r"attribute 'nope'",
        ),
        ("mygames:NAME", r"detector 'mygames:NAME' is a str, not a function"),
        ("mygames", r"expected 'module:attr'"),
    ],
)
def test_a_bad_detector_is_one_line(own_folder, run_dir, capsys, target, message):
    assert cli.main(["games", str(run_dir), "--detector", target]) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1
    assert re.search(message, err), err


@pytest.mark.slow
def test_a_broken_entry_point_is_one_line_and_the_rest_still_runs(
    broken_entry_point, run_dir, capsys
):
    assert cli.main(["games", str(run_dir)]) == 0
    out = capsys.readouterr().out
    assert "passing" in out
    (line,) = [line for line in out.splitlines() if line.startswith("skipped: ")]
    assert "detector plugin 'tag'" in line
    assert (
        "entry point 'no_such_lab_module:detect' in group 'cocreate_ma.games' of lab-games" in line
    )
    assert "ModuleNotFoundError: No module named 'no_such_lab_module'" in line
    assert cli.main(["games", "--list"]) == 0
    assert "tag  no_such_lab_module:detect  (unavailable: detector plugin 'tag'" in (
        capsys.readouterr().out
    )


@pytest.mark.slow
def test_run_writes_its_records_with_a_broken_detector_plugin(broken_entry_point, tmp_path, capsys):
    out = tmp_path / "r"
    argv = ["run", "ball_passing", "--duration", "2", "--out", str(out), "--quiet"]
    assert cli.main(argv) == 0
    printed = [line for line in capsys.readouterr().out.splitlines() if "skipped" in line]
    assert len(printed) == 1 and printed[0].startswith("skipped: detector plugin 'tag'")
    summary = json.loads((out / "summary.json").read_text())
    (skipped,) = summary["games"]["skipped_detectors"]
    assert "detector plugin 'tag'" in skipped and "ModuleNotFoundError" in skipped
    assert (out / "trajectory.parquet").exists()


@pytest.mark.slow
def test_the_games_table_explains_itself(run_dir, capsys):
    assert cli.main(["games", str(run_dir)]) == 0
    out = capsys.readouterr().out
    assert "key: initiator = the seat that began" in out
    with pytest.raises(SystemExit):
        cli.main(["games", "--help"])
    help_text = capsys.readouterr().out
    assert "'x7 (chance 0.1): A:in A:out cross>B' reads" in help_text
    assert "reciprocated = yes when the cycle" in help_text


def test_player_descriptions_are_plain_text(capsys):
    assert cli.main(["players"]) == 0
    out = capsys.readouterr().out
    assert ":class:" not in out and "``" not in out and ":func:" not in out
    assert cli._plain("Uses :class:`~partners.human.HumanLikePartner` and ``x``.") == (
        "Uses HumanLikePartner and x."
    )
    assert cli._plain(":func:`pkg.f` is **bold**,\n *so*") == "pkg.f is bold, so"


@pytest.mark.parametrize("argv", [["players"], ["games", "--list"], ["scenarios"]])
def test_a_closed_pipe_ends_quietly(argv):
    proc = subprocess.Popen(
        [
            sys.executable,
            "-c",
            "import sys; from cocreate_ma.cli.main import main; sys.exit(main())",
            *argv,
        ],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
    )
    proc.stdout.close()  # the reader is gone before anything is written (like `| head -0`)
    err = proc.stderr.read().decode()
    assert proc.wait(timeout=120) == 141
    assert "Broken pipe" not in err and "Traceback" not in err, err

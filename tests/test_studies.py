"""Studies as data: study files, their checks, the one runner, the table, tests and report."""

from __future__ import annotations

import dataclasses
import json
import math

import pytest
from test_sweep import SCENARIO as QUICK

from cocreate_ma import studies
from cocreate_ma.cli import main as cli
from cocreate_ma.studies import GameOutcome, RunOptions, SessionResult, stats, table
from cocreate_ma.studies.job import check_jobs
from cocreate_ma.studies.plan import seeds

STUDY = """
[study]
description = "random against a picker, and against a waiter"
seeds = 2
measures = ["any", "games", "actions"]
detectors = ["cocreate_ma.games._template:detect"]

[cells.picker]
scenario = "quick.toml"

[cells.waiter]
scenario = "quick.toml"
baseline = true
[cells.waiter.seats.seat_1]
player = "waiter"

[[analyses]]
kind = "contrast"
higher = "picker"
lower = "waiter"
"""

BROKEN_DETECTOR = """
NAME = "broken"


def detect(trajectory):
    raise RuntimeError("cannot count")
"""


@pytest.fixture(autouse=True)
def _clean_detectors(detectors_restored):
    """A study's plugin detectors are registered in the process that runs it: undo that."""


@pytest.fixture
def study_file(tmp_path):
    (tmp_path / "quick.toml").write_text(QUICK)
    path = tmp_path / "mine.toml"
    path.write_text(STUDY)
    return path


def test_fisher_mcnemar_and_wilson_known_values():
    # 8 of 10 against 1 of 10: the hypergeometric tail, computed by hand.
    assert stats.fisher_greater(8, 10, 1, 10) == pytest.approx(0.002739, abs=1e-5)
    assert stats.fisher_greater(1, 10, 8, 10) > 0.99
    assert math.isnan(stats.fisher_greater(0, 0, 1, 2))
    observed, baseline = [True] * 8 + [False] * 4, [False] * 12
    assert stats.mcnemar_greater(observed, baseline) == pytest.approx(0.5**8)
    assert stats.mcnemar_greater([True, False], [True, False]) == 1.0  # nothing discordant
    low, high = stats.wilson(10, 20)
    assert round(low, 3) == 0.299 and round(high, 3) == 0.701 and stats.wilson(0, 20)[0] == 0.0
    assert stats.sign_test([1.0, 2.0, -1.0, 0.0], +1) == {"k": 2, "m": 3, "p": 0.5}


def _result(label, passing, diffs=None):
    return SessionResult(
        label=label,
        scenario="s",
        seed=0,
        seats=("a", "b"),
        seat_params=({}, {}),
        sim_s=60.0,
        games={
            "passing": GameOutcome(passing, 2 * passing, int(passing), diffs),
            "feint": GameOutcome(False),
        },
        games_shifted={"passing": False, "feint": False},
        actions=({"distinct": 5.0, "entropy_bits": 2.0}, {}),
        diagnose={"ball": {"out_of_play_fraction": 0.25}},
    )


def test_the_table_counts_reciprocated_sessions_and_the_second_cycle():
    study = studies.load("emergence")
    diffs = [
        {"ruled_partner_diff": 0.2, "ruled_ball_diff": -0.1, "pred_error_partner_diff": -0.5},
        {"ruled_partner_diff": -0.2, "ruled_ball_diff": None, "pred_error_partner_diff": 0.5},
        None,  # reciprocated, but no agent values
    ]
    results = [_result("passing/agent_fast", True, d) for d in diffs]
    results.append(_result("passing/agent_fast", False, {"ruled_partner_diff": 1.0}))
    (row,) = table.tabulate(study, results)
    assert row["own_game"]["k"] == 3 and row["own_game"]["fraction"] == 0.75
    assert row["second_more_ruled"] == [1, 2] and row["second_less_error"] == [1, 2]
    text = table.markdown(study, [row], table.games_of(results))
    assert "| passing/agent_fast | 4 | passing | 3/4 [" in text and text.count("1/2") == 2
    cocreation = studies.load("cocreation")
    (row,) = table.tabulate(cocreation, [_result("fast", k < 2) for k in range(4)])
    assert row["any"]["k"] == 2 and row["games"]["feint"]["k"] == 0
    assert row["any"]["p_vs_shifted"] == pytest.approx(0.25)  # 2 discordant pairs, one-sided


def test_every_bundled_study_loads_and_every_cell_builds_its_seats():
    # A mistyped seat (an unknown agent key, a memory the key does not apply
    # to) fails here, not 60 sessions into a study.
    assert set(studies.available()) == {"cocreation", "emergence", "exploration", "intent", "paper"}
    for name in studies.available():
        study = studies.load(name)
        check_jobs(studies.jobs(study, RunOptions(seeds=1, single=1)))


def test_the_papers_seeds_meet_other_participants_per_condition():
    study = studies.load("paper")
    got = seeds(study, RunOptions(seeds=3, first_seed=10, single=2))
    assert got == {
        "2 fast": [10, 11, 12],
        "3 slow": [13, 14, 15],
        "1 expert": [16, 17],
        "4 long": [18, 19],
        "random": [10, 11, 12],
    }
    assert {j.label for j in studies.jobs(study, RunOptions(seeds=1, baselines=False))} == {
        "2 fast",
        "3 slow",
        "1 expert",
        "4 long",
    }
    shared = seeds(studies.load("cocreation"), RunOptions(seeds=2))
    assert set(map(tuple, shared.values())) == {(0, 1)}  # the same participants everywhere


@pytest.mark.parametrize(
    ("change", "key", "words"),
    [
        (("seeds = 2", "seedz = 2"), "study.seedz", "did you mean 'seeds'"),
        (("seeds = 2", "seeds = 0"), "study.seeds", "out of range"),
        (('"any", "games"', '"any", "gamez"'), "study.measures", "unknown measure 'gamez'"),
        (
            (
                'scenario = "quick.toml"\n\n[cells.waiter]',
                'scenario = "nowhere.toml"\n\n[cells.waiter]',
            ),
            "cells.picker.scenario",
            "no such scenario file",
        ),
        (
            ('player = "waiter"', 'player = "waiter"\nparams = { hold = 1 }'),
            "cells.waiter.seats.seat_1.params",
            "hold",
        ),
        (('lower = "waiter"', 'lower = "watier"'), "analyses[0].lower", "did you mean 'waiter'"),
        (
            ("baseline = true", 'seeds_of = "picker"'),
            "cells.waiter.seeds_of",
            "shared_seeds = false",
        ),
        (
            ("baseline = true", 'seeds_of = "waiter"'),
            "cells.waiter.seeds_of",
            "shared_seeds = false",
        ),
        (
            ("[cells.waiter]", '[cells." "]\nscenario = "quick.toml"\n\n[cells.waiter]'),
            "cells. ",
            "a cell's name must be non-empty",
        ),
        (
            (
                "[cells.waiter]",
                '[cells."a b"]\nscenario = "quick.toml"\n[cells.a_b]\n'
                'scenario = "quick.toml"\n\n[cells.waiter]',
            ),
            "cells.a_b",
            "same session directory",
        ),
        (
            (
                'scenario = "quick.toml"\n\n[cells.waiter]',
                'scenario = "quick.toml"\nreference = { passing = 1 }\n\n[cells.waiter]',
            ),
            "cells.picker.reference.n",
            "missing",
        ),
        (
            (
                'scenario = "quick.toml"\n\n[cells.waiter]',
                'scenario = "quick.toml"\nreference = { n = 2, passing = 3 }\n\n[cells.waiter]',
            ),
            "cells.picker.reference.passing",
            "out of range",
        ),
        (('lower = "waiter"', 'lower = "picker"'), "analyses[0].lower", "with itself"),
        (
            (
                'scenario = "quick.toml"\n\n[cells.waiter]',
                'scenario = "quick.toml"\nworld = "afrod"\n\n[cells.waiter]',
            ),
            "cells.picker.world",
            "did you mean 'afford'",
        ),
        (("seeds = 2", "seeds = 2\nduration_s = 0.01"), "study.duration_s", "out of range"),
    ],
)
def test_a_malformed_study_names_the_file_the_key_and_the_reason(study_file, change, key, words):
    study_file.write_text(STUDY.replace(*change))
    with pytest.raises(studies.StudyFileError) as caught:
        studies.load(study_file)
    assert caught.value.source == str(study_file) and caught.value.key == key
    assert words in str(caught.value)


def test_validate_lists_every_problem_of_a_study_file(study_file, capsys):
    assert cli.main(["validate", str(study_file)]) == 0
    assert "ok: mine: random against a picker, and against a waiter (2 cells)" in (
        capsys.readouterr().out
    )
    study_file.write_text(STUDY.replace("seeds = 2", "seedz = 2").replace("kind =", "knid ="))
    assert cli.main(["validate", str(study_file)]) == 2
    err = capsys.readouterr().err.splitlines()
    assert len(err) == 3  # seedz, knid, and the analysis that then has no kind
    assert all(line.startswith(f"cocreate: error: {study_file}: ") for line in err)


@pytest.mark.slow
def test_a_users_study_runs_with_its_plugin_detector_everywhere(study_file, tmp_path, capsys):
    out = tmp_path / "out"
    argv = ["study", str(study_file), "--workers", "1", "--quiet", "--out", str(out)]
    assert cli.main(argv) == 0
    printed = capsys.readouterr().out
    assert "| cell | n | any game | passing |" in printed and "| mirroring |" in printed
    assert "### picker > waiter" in printed
    rows = json.loads((out / "table.json").read_text())
    assert [r["cell"] for r in rows] == ["picker", "waiter"]
    assert "mirroring" in rows[0]["games"]  # the plugin's game is a column of the table
    found = studies.results.load(out)
    assert [(r.label, r.seed) for r in found] == [
        ("picker", 0),
        ("picker", 1),
        ("waiter", 0),
        ("waiter", 1),
    ]
    assert all("mirroring" in r.games for r in found)
    assert "![emergence](figures/emergence.png)" in (out / "report.md").read_text()
    assert cli.main(["plot", str(out)]) == 0  # the study's figures, from its directory alone
    assert cli.main(["diagnose", str(out)]) == 0  # one funnel per cell
    printed = capsys.readouterr().out
    assert f"{out}: picker (random vs picker, 2 sessions)" in printed
    assert f"{out}: waiter (random vs waiter, 2 sessions)" in printed


@pytest.mark.slow
def test_a_failing_plugin_detector_is_contained_and_named(study_file, tmp_path, capsys):
    (tmp_path / "broken_games.py").write_text(BROKEN_DETECTOR)
    out = tmp_path / "out"
    argv = ["sweep", str(tmp_path / "quick.toml"), "--seeds", "1", "--workers", "1", "--quiet"]
    argv += ["--detector", "broken_games:detect", "--plugin-path", str(tmp_path)]
    assert cli.main([*argv, "--out", str(out)]) == 0
    (result,) = studies.results.load(out)
    assert "broken" not in result.games and "passing" in result.games
    assert "detector 'broken'" in result.skipped[0] and "cannot count" in result.skipped[0]
    report = (out / "report.md").read_text()
    assert "Detector plugins that failed" in report and "cannot count" in report
    printed = capsys.readouterr().out
    assert f"cocreate diagnose {out}" in printed


@pytest.mark.slow
def test_an_entry_point_detector_reaches_a_study_on_a_process_pool(tmp_path, monkeypatch, capsys):
    dist = tmp_path / "site" / "lab_games-0.1.dist-info"
    dist.mkdir(parents=True)
    (dist / "METADATA").write_text("Metadata-Version: 2.1\nName: lab-games\nVersion: 0.1\n")
    entry = "[cocreate_ma.games]\nmirror = cocreate_ma.games._template:detect\n"
    (dist / "entry_points.txt").write_text(entry)
    monkeypatch.syspath_prepend(str(tmp_path / "site"))  # spawned workers inherit sys.path
    (tmp_path / "quick.toml").write_text(QUICK)
    out = tmp_path / "out"
    argv = ["sweep", str(tmp_path / "quick.toml"), "--seeds", "2", "--workers", "2", "--quiet"]
    assert cli.main([*argv, "--out", str(out)]) == 0
    assert "| mirror |" in capsys.readouterr().out
    assert all("mirror" in r.games for r in studies.results.load(out))
    assert "mirror" in json.loads((out / "table.json").read_text())[0]["games"]


@pytest.mark.parametrize(
    ("cells", "key"),
    [
        ('[cells.a]\nscenario = "quick.toml"\nseeds_of = "a"\n', "cells.a.seeds_of"),
        (
            '[cells.a]\nscenario = "quick.toml"\n[cells.b]\nscenario = "quick.toml"\nseeds_of = "a"'
            '\n[cells.c]\nscenario = "quick.toml"\nseeds_of = "b"\n',
            "cells.c.seeds_of",
        ),
    ],
    ids=["itself", "a chain"],
)
def test_seeds_of_names_a_cell_with_seeds_of_its_own(study_file, cells, key):
    study_file.write_text("[study]\nshared_seeds = false\n" + cells)
    with pytest.raises(studies.StudyFileError) as caught:
        studies.load(study_file)
    assert caught.value.key == key and "seeds of its own" in caught.value.reason


def test_a_run_with_no_cell_left_is_one_line_and_a_study_file_is_no_scenario(study_file, capsys):
    argv = ["study", str(study_file), "--cells", "waiter", "--no-baseline"]
    assert cli.main(argv) == 2
    assert "no cell to run" in capsys.readouterr().err
    assert cli.main(["run", str(study_file)]) == 2
    assert "a study file, not a scenario: run it with cocreate study" in capsys.readouterr().err


@pytest.mark.slow
def test_distinct_actions_are_counted_by_session_time(tmp_path):
    (tmp_path / "quick.toml").write_text(QUICK.replace("6.0", "35.0"))
    result = studies.run_job(studies.Job(str(tmp_path / "quick.toml"), 0))
    by_s = result.actions[0]["distinct_by_s"]
    # The random player picks a grid action a second: about 30 decisions by 30 s.
    assert set(by_s) == {"30"} and 15 <= by_s["30"] <= result.actions[0]["distinct"]


@pytest.mark.slow
def test_a_cell_runs_in_the_world_it_names(study_file):
    study_file.write_text(
        STUDY.replace(
            'scenario = "quick.toml"\n\n[cells.waiter]',
            'scenario = "quick.toml"\nworld = "afford"\n\n[cells.waiter]',
        )
    )
    from cocreate_ma.studies.plan import jobs

    planned = jobs(studies.load(study_file), RunOptions(seeds=1, duration_s=0.5))
    assert {job.label: job.world for job in planned} == {"picker": "afford", "waiter": None}
    from cocreate_ma.studies.job import run_job

    out = study_file.parent / "picker_run"
    job = next(j for j in planned if j.label == "picker")
    run_job(dataclasses.replace(job, out_dir=str(out)))
    sidecar = json.loads((out / "trajectory.json").read_text())
    assert sidecar["env"]["world"]["reach_max_m"] == 1.3


def test_map_local_keeps_the_order_and_raises_the_first_error():
    from cocreate_ma.studies.pool import map_local

    assert map_local(abs, [-3, 1, -2], workers=2) == [3, 1, 2]
    assert map_local(abs, [-4], workers=2) == [4]  # one item: in this process
    with pytest.raises(ValueError, match="invalid literal"):
        map_local(int, ["1", "x", "2"], workers=2)

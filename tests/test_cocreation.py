"""The co-creation study: cells, chance baselines, Fisher tests, on real short sessions."""

from __future__ import annotations

import json
import math

import pytest

from cocreate_ma.cli.main import main
from cocreate_ma.studies import cocreation, results
from cocreate_ma.studies.sweep import check_jobs


def test_fisher_one_sided_known_values():
    # 8 of 10 against 1 of 10: the hypergeometric tail, computed by hand.
    assert cocreation.fisher_greater(8, 10, 1, 10) == pytest.approx(0.002739, abs=1e-5)
    assert cocreation.fisher_greater(1, 10, 8, 10) > 0.99
    assert cocreation.fisher_greater(5, 10, 5, 10) > 0.5
    assert math.isnan(cocreation.fisher_greater(0, 0, 1, 2))


def test_unknown_cell_is_refused():
    with pytest.raises(ValueError, match="unknown cells"):
        cocreation.jobs([0], cells=["fastest"])


def test_every_cell_builds_its_seats():
    # A mistyped seat override (an unknown agent key, a memory the key does not
    # apply to) fails here, not 60 sessions into a study.
    check_jobs(cocreation.jobs([0], cells=list(cocreation.CELLS)))


@pytest.mark.slow
def test_cli_runs_cells_and_writes_baselines(tmp_path, capsys):
    out = tmp_path / "cc"
    code = main(
        [
            "cocreation",
            "--seeds",
            "1",
            "--duration",
            "25",
            "--cells",
            "fast",
            "random_random",
            "--workers",
            "1",
            "--out",
            str(out),
        ]
    )
    assert code == 0
    table = capsys.readouterr().out
    assert "| fast | 1 |" in table and "| random_random | 1 |" in table
    assert "fast > random" not in table  # that cell was not run
    data = {"rows": json.loads((out / "table.json").read_text()), "sessions": results.load(out)}
    assert {r["cell"] for r in data["rows"]} == {"fast", "random_random"}
    for session in data["sessions"]:
        assert set(session["games_shifted"]) == set(cocreation.GAMES)
        assert 0.0 <= session["diagnose"]["ball"]["out_of_play_fraction"] <= 1.0
    row = data["rows"][0]
    assert row["any"] <= row["n"] and row["any_shifted"] <= row["n"]


def test_cli_names_a_bad_cell(capsys):
    assert main(["cocreation", "--cells", "nope"]) == 2
    assert "nope" in capsys.readouterr().err


def test_mcnemar_on_paired_sessions():
    observed = [True] * 8 + [False] * 4
    baseline = [False] * 8 + [False] * 4
    assert cocreation.mcnemar_greater(observed, baseline) == pytest.approx(0.5**8)
    assert cocreation.mcnemar_greater(baseline, observed) == pytest.approx(1.0)
    assert cocreation.mcnemar_greater([True, False], [True, False]) == 1.0  # nothing discordant

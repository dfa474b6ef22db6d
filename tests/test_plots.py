"""Figures from records alone: cocreate plot on a recorded run, the study figures, the report."""

from __future__ import annotations

import json
import shutil

import pytest
from matplotlib.figure import Figure

from cocreate_ma import games
from cocreate_ma.cli import main as cli
from cocreate_ma.games.base import Cycle, Detection
from cocreate_ma.record import decisions
from cocreate_ma.record.trajectory import Trajectory
from cocreate_ma.reports.plots import action_space, study, timeline
from cocreate_ma.studies import GameOutcome, SessionResult

pytestmark = pytest.mark.slow
PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    """A 12 s session recorded with snapshots, moved away from where it was run."""
    root = tmp_path_factory.mktemp("plots")
    argv = ["run", "paper_condition_2", "--seed", "3", "--duration", "12", "--quiet"]
    assert cli.main([*argv, "--out", str(root / "recorded")]) == 0
    shutil.move(root / "recorded", root / "moved")  # only the files travel
    return root / "moved"


def _valid(path):
    data = path.read_bytes()
    return data.startswith(PNG_MAGIC) if path.suffix == ".png" else b"<svg" in data[:2000]


def test_plot_writes_png_and_svg_of_every_run_figure(run, capsys):
    assert cli.main(["plot", str(run), "--at", "4", "9"]) == 0
    printed = capsys.readouterr().out.split()
    stems = ("timeline", "ruled_error_seat0", "motiv_habit_trust_seat0", "action_space_seat0")
    expected = {str(run / "figures" / f"{s}.{e}") for s in stems for e in ("png", "svg")}
    assert set(printed) == expected
    for path in map(type(run), printed):
        assert _valid(path) and path.stat().st_size > 5_000


def test_the_action_space_has_the_125_actions_at_each_time(run):
    fig = action_space.figure(decisions.load(run), Trajectory.load(run), 0, [4, 9])
    axes = fig.axes[:-1]  # the last is the colour bar
    assert len(axes) == 4  # two rule types x two times
    for ax in axes:
        points = [len(c.get_offsets()) for c in ax.collections]
        assert sum(points[:2]) == 125 and points[2] == 1  # every action, and the chosen one
        assert ax.get_xscale() == "log"


def test_plot_says_what_is_missing(run, tmp_path, capsys):
    assert cli.main(["plot", str(run), "--at", "-1"]) == 2
    assert "no decision at or before -1 s" in capsys.readouterr().err
    bare = tmp_path / "bare"
    bare.mkdir()
    shutil.copy(run / "trajectory.parquet", bare)
    shutil.copy(run / "trajectory.json", bare)
    assert cli.main(["plot", str(bare), "--at", "5"]) == 2
    assert "without snapshots" in capsys.readouterr().err
    assert cli.main(["plot", str(tmp_path / "nowhere")]) == 2


def test_each_game_is_shaded_and_named_on_the_timeline(run):
    trajectory = Trajectory.load(run)
    found = [
        Detection("passing", (0, 1), 0, (Cycle(2.0, 4.0), Cycle(4.0, 6.5))),
        Detection("feint", (0, 1), 1, (Cycle(8.0, 9.0),)),
    ]
    catalogue = games.Catalogue(tuple(found), ())
    fig = timeline.figure(trajectory, catalogue)
    top = fig.axes[0]
    spans = [p for p in top.patches if p.get_x() in (2.0, 8.0)]
    assert len(spans) == 2
    assert {t.get_text() for t in top.texts} >= {"passing x2", "feint x1"}
    # the reciprocated game is shaded darker than the one done once
    alpha = {p.get_x(): p.get_alpha() for p in spans}
    assert alpha[2.0] > alpha[8.0]
    assert isinstance(fig, Figure)


def _result(label, seed, passing, shifted, windows):
    names = ("passing", "rolling", "drop_take", "feint", "complementary")
    games_ = {g: GameOutcome(False) for g in names}
    games_["passing"] = GameOutcome(passing, max_cycles=2 * passing)
    return SessionResult(
        label=label,
        scenario="s",
        seed=seed,
        seats=("a", "b"),
        seat_params=({}, {}),
        sim_s=60.0,
        games=games_,
        games_shifted={g: (g == "passing" and shifted) for g in games_},
        actions=({"entropy_bits_per_window": windows}, {}),
    )


def test_study_figures_show_rates_baselines_and_entropy():
    results = [_result("fast", s, s < 3, s == 0, [4.0, 3.0]) for s in range(4)]
    results += [_result("slow", s, False, False, [2.0, 1.0]) for s in range(4, 8)]
    fig = study.emergence_figure(results, {"fast": {"n": 5, "passing": 4}})
    ax = fig.axes[0]
    heights = [round(b.get_height(), 3) for b in ax.patches]
    assert heights[0] == 0.75 and heights[6] == 0.0  # passing: 3 of 4 fast, 0 of 4 slow
    assert "time-shift chance baseline" in [t.get_text() for t in ax.get_legend().get_texts()]
    every = [_result("all", s, True, False, [1.0]) for s in range(60)]
    study.emergence_figure(every)  # a cell that always reciprocates: its interval ends at 1
    fig = study.entropy_figure(results)
    means = [line.get_ydata().tolist() for line in fig.axes[0].lines if line.get_label()[0] != "_"]
    assert means == [[4.0, 3.0], [2.0, 1.0]]


def test_study_paper_writes_its_report_from_its_directory(tmp_path, capsys):
    out = tmp_path / "paper"
    argv = ["study", "paper", "--seeds", "1", "--no-baseline", "--duration", "4"]
    assert cli.main([*argv, "--workers", "1", "--quiet", "--out", str(out)]) == 0
    report = (out / "report.md").read_text()
    # passing, rolling, drop_take ... beside the paper's (4 s sessions are too short to shift)
    assert "| 2 fast | 1 | 0/1 · ref 0/5 | 0/1 · ref 1/5 | 0/1 · ref 2/5 |" in report
    assert "- **2 fast**: participants, fast (γ = 3), 3 min (`paper_condition_2`)." in report
    assert "Every session ran 4 s" in report
    assert "chosen as" in report and "Fisher exact" in report
    command = "cocreate study paper --seeds 1 --duration 4 --workers 1 --no-baseline"
    assert f"`{command} --out {out}`" in report
    for line in report.splitlines():
        if line.startswith("!["):
            assert _valid(out / line.split("(")[1].rstrip(")"))
    html = (out / "report.html").read_text()
    assert "data:image/png;base64," in html and "<table>" in html
    analysis = json.loads((out / "analysis.json").read_text())
    assert [r["cell"] for r in analysis["rows"]] == ["2 fast", "3 slow", "1 expert", "4 long"]
    (contrast,) = [a for a in analysis["analyses"] if a["kind"] == "contrast"]
    assert contrast["games"]["any"]["reference"] == [4, 5, 1, 5]


def test_a_reports_representatives_are_recorded_and_drawn_on_the_pool(tmp_path):
    # Two seeds a cell: the representative is recorded again, on a worker, with its figures.
    out = tmp_path / "paper"
    argv = ["study", "paper", "--seeds", "2", "--cells", "2 fast", "--duration", "4"]
    assert cli.main([*argv, "--workers", "2", "--quiet", "--out", str(out)]) == 0
    analysis = json.loads((out / "analysis.json").read_text())
    where = out / analysis["representatives"]["2 fast"]["dir"]
    assert (where / "trajectory.parquet").exists() and (where / "decisions.parquet").exists()
    report = (out / "report.md").read_text()
    drawn = [line.split("(")[1].rstrip(")") for line in report.splitlines() if "![" in line]
    assert any(p.startswith(analysis["representatives"]["2 fast"]["dir"]) for p in drawn)
    assert all(_valid(out / p) for p in drawn)

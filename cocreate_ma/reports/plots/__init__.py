"""Figures from records alone: a run directory or a study directory, never a live session.

Every figure is drawn with matplotlib's object API (``matplotlib.figure.Figure``,
rendered by the Agg canvas; no pyplot state, no display needed) and written as
PNG and SVG side by side. One module per kind of figure:

- :mod:`~cocreate_ma.reports.plots.timeline`: the interaction over time (paper Fig. 13);
- :mod:`~cocreate_ma.reports.plots.indices`: ruled and prediction error with each
  game's cycles (Fig. 14), and motiv, habit and trust per rule type;
- :mod:`~cocreate_ma.reports.plots.action_space`: all 125 actions in ruled-habit space
  at given times (Fig. 15-17), from ``decisions.parquet``;
- :mod:`~cocreate_ma.reports.plots.study`: emergence rates with intervals and
  baselines, and action entropy over time, over a study's sessions.

:func:`plot_run` draws every figure a run directory supports, and
:func:`plot_study` those of a study directory.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from pathlib import Path
from typing import Any

#: One colour per seat (0: the robot's side, 1: the partner's), and the ball's.
SEAT_COLOURS = ("tab:blue", "tab:orange")
BALL_COLOUR = "tab:green"
#: One colour per game, for shading.
GAME_COLOURS = {
    "passing": "tab:purple",
    "rolling": "tab:cyan",
    "drop_take": "tab:olive",
    "feint": "tab:red",
    "complementary": "tab:brown",
}


def save(fig: Any, stem: str | os.PathLike[str]) -> list[Path]:
    """Write ``fig`` as ``stem.png`` and ``stem.svg``; return both paths."""
    stem = Path(stem)
    stem.parent.mkdir(parents=True, exist_ok=True)
    paths = [stem.with_suffix(".png"), stem.with_suffix(".svg")]
    fig.savefig(paths[0], dpi=120)
    # The layout the PNG drew is kept: computing it again costs a sixth of the drawing.
    fig.set_layout_engine("none")
    fig.savefig(paths[1])
    return paths


def agent_seats(trajectory: Any) -> list[int]:
    """Seats whose player logged the co-creation agent's indices."""
    names = trajectory.table.column_names
    return [s for s in (0, 1) if any(n.startswith(f"seat{s}_ruled_") for n in names)]


def rule_names(trajectory: Any, seat: int) -> list[str]:
    """The rule types a seat's agent logged (``partner``, ``ball``, ...)."""
    prefix = f"seat{seat}_ruled_"
    return [n[len(prefix) :] for n in trajectory.table.column_names if n.startswith(prefix)]


def title(trajectory: Any) -> str:
    """A one-line description of a recorded session: scenario, seed, players."""
    meta = trajectory.meta
    scenario = (meta.get("scenario") or {}).get("id", "?")
    players = [p.get("class", "?").rsplit(":", 1)[-1] for p in meta.get("players", [])]
    who = " vs ".join(players) if players else "?"
    return f"{scenario}, seed {meta.get('seed', '?')}: {who}"


#: The titles of a study's figures (the report's and ``cocreate plot``'s).
STUDY_TITLE = "Reciprocated games per cell"
ENTROPY_TITLE = "Action entropy over time"


def plot_study(
    directory: str | os.PathLike[str], out_dir: str | os.PathLike[str] | None = None
) -> list[Path]:
    """Draw a study directory's figures (one group per cell) from its ``results.jsonl``.

    The references (the paper's counts) come from the study it records (``study.json``).

    Raises:
        FileNotFoundError: No ``results.jsonl`` in ``directory``.
    """
    from cocreate_ma.reports.plots import study
    from cocreate_ma.studies import results

    found = results.load(directory)
    recorded = results.definition(directory).get("study", {})
    cells = recorded.get("cells", {})
    references = {name: c["reference"] for name, c in cells.items() if "reference" in c}
    out = Path(out_dir) if out_dir is not None else Path(directory) / "figures"
    fig = study.emergence_figure(found, references or None, STUDY_TITLE)
    paths = save(fig, out / "emergence")
    # The cells the study's report draws; every cell for a study that names none.
    entropy = recorded.get("entropy_cells") or None
    return paths + save(study.entropy_figure(found, entropy, ENTROPY_TITLE), out / "entropy")


def plot_run(
    run: str | os.PathLike[str],
    out_dir: str | os.PathLike[str] | None = None,
    at_s: Sequence[float] = (),
) -> list[Path]:
    """Draw a run's figures into ``out_dir`` (default ``RUN/figures``); return the files.

    Always the timeline; for each agent seat the indices figures; with
    ``at_s`` (and snapshots recorded) the action-space figure at those times.

    Raises:
        FileNotFoundError: No trajectory at ``run``, or ``at_s`` given for a
            run recorded without snapshots.
        ValueError: An agent seat took no decision by one of ``at_s``, or one
            of them is after the session's end.
    """
    from cocreate_ma import games
    from cocreate_ma.record import decisions
    from cocreate_ma.record.trajectory import Trajectory
    from cocreate_ma.reports.plots import action_space, indices, timeline

    run = Path(run)
    trajectory = Trajectory.load(run)
    end_s = float(trajectory.table.column("t_s")[-1].as_py()) if trajectory.table.num_rows else 0.0
    late = [t for t in at_s if t > end_s]
    if late:
        raise ValueError(f"--at {late[0]:g}: after the session's end ({end_s:g} s)")
    out = Path(out_dir) if out_dir is not None else (run if run.is_dir() else run.parent)
    if out_dir is None:
        out = out / "figures"
    catalogue = games.detect(trajectory)
    directory = run if run.is_dir() else run.parent
    snapshots = None
    if (directory / decisions.DECISIONS_FILE).exists():
        snapshots = decisions.load(directory)
    elif at_s:
        decisions.load(directory)  # raises with the reason
    for seat in agent_seats(trajectory) if snapshots is not None else ():
        for t in at_s:  # a time before the first decision fails before any drawing
            decisions.at(snapshots, seat, t)
    paths = save(timeline.figure(trajectory, catalogue), out / "timeline")
    for seat in agent_seats(trajectory):
        fig = indices.figure(trajectory, catalogue, seat)
        paths += save(fig, out / f"ruled_error_seat{seat}")
        fig = indices.values_figure(trajectory, seat, snapshots)
        paths += save(fig, out / f"motiv_habit_trust_seat{seat}")
        if at_s and snapshots is not None:
            fig = action_space.figure(snapshots, trajectory, seat, at_s)
            paths += save(fig, out / f"action_space_seat{seat}")
    return paths

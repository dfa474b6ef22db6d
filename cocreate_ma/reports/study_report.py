"""Any study's report: its table, its tests, its figures; ``report.md`` and ``report.html``.

:func:`analyse` turns a study's sessions into every number of the report
(the table of its measures, the tests of its analyses, the representative
session of each cell); :func:`write_report` writes them, with the figures,
into the study directory.
"""

from __future__ import annotations

import dataclasses
import json
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from cocreate_ma.record.trajectory import strict_value
from cocreate_ma.reports import plots, report
from cocreate_ma.reports.plots import plot_run, save
from cocreate_ma.reports.plots import study as study_plots
from cocreate_ma.studies import analyses, table
from cocreate_ma.studies.definition import Study
from cocreate_ma.studies.job import Job, run_job
from cocreate_ma.studies.plan import session_dir
from cocreate_ma.studies.pool import map_local, run_jobs
from cocreate_ma.studies.result import SessionResult

__all__ = ["analyse", "representative", "write_report", "write_tables"]


def analyse(study: Study, results: Sequence[SessionResult]) -> dict[str, Any]:
    """Every number of the report: ``rows``, ``analyses``, ``games``, ``representatives``."""
    games = table.games_of(results)
    by: dict[str, list[SessionResult]] = {}
    for r in results:
        by.setdefault(r.label, []).append(r)
    return {
        "rows": table.tabulate(study, results),
        "analyses": analyses.analyse(study, results, games),
        "games": games,
        "representatives": {label: representative(group) for label, group in by.items()},
        "skipped": [list(r.skipped) for r in results if r.skipped],
        "n_sessions": len(results),
    }


def representative(group: Sequence[SessionResult]) -> dict[str, Any]:
    """The session of a cell whose figures the report shows, and why.

    The session with the longest reciprocated run of any game (most cycles;
    ties: the lowest seed); with none reciprocated, the lowest seed.
    """
    best = max(group, key=lambda r: (r.max_cycles() * r.reciprocated(), -r.seed))
    if best.reciprocated():
        game = max(best.games, key=lambda g: best.games[g].max_cycles)
        why = (
            f"the longest reciprocated run: {game}, {best.max_cycles()} cycles (ties: lowest seed)"
        )
    else:
        why = "no session reciprocated a game: the lowest seed"
    return {"seed": best.seed, "scenario": best.scenario, "why": why}


def text(study: Study, numbers: Mapping[str, Any]) -> str:
    """The table and the tests as markdown (what a study prints)."""
    out = table.markdown(study, numbers["rows"], numbers["games"])
    tests = analyses.markdown(numbers["analyses"])
    return out + ("\n\n" + tests if tests else "")


def write_tables(out: Path, study: Study, numbers: Mapping[str, Any]) -> None:
    """``table.json`` (the rows), ``table.md`` and ``analysis.json`` in ``out``."""
    # Strict JSON, as the sidecars: a p-value of an empty cell is "nan", not NaN.
    (out / "table.json").write_text(
        json.dumps(strict_value(numbers["rows"]), indent=1, allow_nan=False) + "\n"
    )
    (out / "table.md").write_text(text(study, numbers) + "\n")
    (out / "analysis.json").write_text(
        json.dumps(strict_value(dict(numbers)), indent=1, allow_nan=False) + "\n"
    )


def write_report(
    out: Path,
    study: Study,
    results: Sequence[SessionResult],
    failed: Sequence[Mapping[str, Any]],
    jobs: Sequence[Job],
    meta: Mapping[str, Any],
    *,
    workers: int | None = None,
    scheduler: str | None = None,
    numbers: dict[str, Any] | None = None,
) -> Path:
    """Analyse, draw and write the report in ``out``; return ``report.md``.

    ``numbers`` is :func:`analyse` of the same results, if already computed.

    With the study's ``representatives``, each cell's representative session
    is run again (the same seed gives the same session) with its trajectory
    and snapshots recorded under ``out/sessions/``, unless it is there
    already (a cell of one session records it while the study runs), and its
    figures are drawn from those files.
    """
    numbers = analyse(study, results) if numbers is None else numbers
    references = {n: c.reference for n, c in study.cells.items() if c.reference is not None}
    fig = study_plots.emergence_figure(results, references or None, plots.STUDY_TITLE)
    paths = save(fig, out / "figures" / "emergence")
    if study.entropy_cells:
        fig = study_plots.entropy_figure(results, study.entropy_cells, plots.ENTROPY_TITLE)
        paths += save(fig, out / "figures" / "entropy")
    figures = {"The study": [str(p.relative_to(out)) for p in paths if p.suffix == ".png"]}
    if study.representatives:
        figures |= _representatives(out, numbers, results, jobs, workers, scheduler)
    write_tables(out, study, numbers)
    markdown = report.study_markdown(study, numbers, meta, figures, failed)
    path = out / "report.md"
    path.write_text(markdown)
    title = study.title or study.description or study.id
    (out / "report.html").write_text(report.to_html(markdown, out, title))
    return path


def _representatives(
    out: Path,
    numbers: dict[str, Any],
    results: Sequence[SessionResult],
    jobs: Sequence[Job],
    workers: int | None,
    scheduler: str | None,
) -> dict[str, list[str]]:
    by_label = {j.label: j for j in jobs}
    length = {(r.label, r.seed): r.sim_s for r in results}
    tasks: list[_Task] = []
    for label, rep in numbers["representatives"].items():
        where = out / session_dir(label, rep["seed"])
        rep["dir"] = str(where.relative_to(out))
        rerun = None
        if not (where / "trajectory.parquet").exists():
            if label not in by_label:
                continue
            base = by_label[label]
            rerun = dataclasses.replace(base, seed=rep["seed"], out_dir=str(where), decisions=True)
        tasks.append((label, rerun, str(where), _figure_times(results, label, rep["seed"])))
    if scheduler is not None:  # the sessions on the cluster, the drawing here
        run_jobs([t[1] for t in tasks if t[1] is not None], scheduler=scheduler)
        tasks = [(label, None, where, at) for label, _, where, at in tasks]
    # Each cell's session and figures on a worker of its own, the longest first,
    # so that a 14-minute session's figures do not end the report alone.
    seeds = {label: rep["seed"] for label, rep in numbers["representatives"].items()}
    order = sorted(
        range(len(tasks)), key=lambda i: -length.get((tasks[i][0], seeds[tasks[i][0]]), 0.0)
    )
    drawn = dict(zip(order, map_local(_draw, [tasks[i] for i in order], workers), strict=True))
    figures = {}
    for i, (label, *_) in enumerate(tasks):
        paths = drawn[i]
        if paths is None:
            continue
        figures[f"Representative session: {label}"] = [
            str(Path(p).relative_to(out))
            for p in paths
            if p.endswith(".png") and "seat1" not in Path(p).name
        ]
    return figures


#: A representative's drawing: its cell, the job that records it (None if it
#: is recorded already), its directory and the action-space figure's times.
_Task = tuple[str, Job | None, str, list[float]]


def _draw(task: _Task) -> list[str] | None:
    """Record a representative session if it is not yet, then draw its figures."""
    _, rerun, directory, at = task
    if rerun is not None:
        run_job(rerun)
    where = Path(directory)
    if not (where / "trajectory.parquet").exists():
        return None
    if not (where / "decisions.parquet").exists():  # a player without snapshots
        at = []
    try:
        paths = plot_run(where, where / "figures", at_s=at)
    except ValueError:  # no decision by one of the times
        paths = plot_run(where, where / "figures")
    return [str(p) for p in paths]


def _figure_times(results: Sequence[SessionResult], label: str, seed: int) -> list[float]:
    """Action-space times: the longest run's first two cycle starts and its second's end.

    As the paper's 21, 31 and 40 s (passing reciprocated in 21-31 and 31-40 s);
    without a reciprocated run, 21, 31 and 40 s within the session.
    """
    for r in results:
        if r.label != label or r.seed != seed:
            continue
        cycles = (r.longest_run or {}).get("cycles")
        if cycles:
            return [round(cycles[0][0], 1), round(cycles[1][0], 1), round(cycles[1][1], 1)]
        return [t for t in (21.0, 31.0, 40.0) if t < r.sim_s] or [r.sim_s / 2]
    return [21.0, 31.0, 40.0]

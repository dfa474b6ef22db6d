"""The paper study's report: analysis, figures and ``report.md`` / ``report.html``."""

from __future__ import annotations

import json
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from cocreate_ma.record.trajectory import strict_value
from cocreate_ma.reports import report
from cocreate_ma.reports.plots import plot_run, save
from cocreate_ma.reports.plots import study as study_plots
from cocreate_ma.studies.paper_study import PAPER, analyse, session_dir
from cocreate_ma.studies.sweep import Job, run_jobs

__all__ = ["write_report"]


def write_report(
    out: Path,
    results: Sequence[Mapping[str, Any]],
    failed: Sequence[Mapping[str, Any]],
    jobs: Sequence[Job],
    meta: Mapping[str, Any],
    *,
    workers: int | None = None,
    scheduler: str | None = None,
) -> Path:
    """Analyse, draw and write ``report.md`` / ``report.html`` in ``out``; return report.md.

    Each condition's representative session is run again (the same seed
    gives the same session) with its trajectory and snapshots recorded
    under ``out/sessions/``, unless it is there already (conditions 1 and 4
    record theirs while the study runs), and its figures are drawn from
    those files.
    """
    analysis = analyse(results)
    (out / "analysis.json").write_text(
        json.dumps(strict_value(analysis), indent=1, allow_nan=False) + "\n"
    )
    figures: dict[str, list[str]] = {}
    fig = study_plots.emergence_figure(
        results, PAPER, "Reciprocated games per condition (simulated vs the paper)"
    )
    paths = save(fig, out / "figures" / "emergence")
    fig = study_plots.entropy_figure(
        results, ["2 fast", "3 slow", "random"], "Action entropy over time: fast vs slow"
    )
    paths += save(fig, out / "figures" / "entropy")
    figures["The study"] = [str(p.relative_to(out)) for p in paths if p.suffix == ".png"]
    reruns = []
    by_label = {j.label: j for j in jobs}
    for label, rep in analysis["representatives"].items():
        base = by_label[label]
        where = out / session_dir(label, rep["seed"])
        rep["dir"] = str(where.relative_to(out))
        if not (where / "trajectory.parquet").exists():
            reruns.append(
                Job(
                    base.scenario,
                    rep["seed"],
                    label=label,
                    seats=base.seats,
                    out_dir=str(where),
                    duration_s=base.duration_s,
                    decisions=True,
                )
            )
    if reruns:
        run_jobs(reruns, workers=workers, scheduler=scheduler)
    for label, rep in analysis["representatives"].items():
        where = out / rep["dir"]
        at = _figure_times(results, label, rep["seed"])
        if not (where / "decisions.parquet").exists():  # a player without snapshots
            at = []
        try:
            paths = plot_run(where, where / "figures", at_s=at)
        except ValueError:  # no decision by one of the times
            paths = plot_run(where, where / "figures")
        pngs = [
            str(p.relative_to(out)) for p in paths if p.suffix == ".png" and "seat1" not in p.name
        ]
        figures[f"Representative session: {label}"] = pngs
    (out / "analysis.json").write_text(
        json.dumps(strict_value(analysis), indent=1, allow_nan=False) + "\n"
    )
    text = report.paper_markdown(analysis, meta, figures, failed)
    path = out / "report.md"
    path.write_text(text)
    (out / "report.html").write_text(report.to_html(text, out, "The paper's study, simulated"))
    return path


def _figure_times(results: Sequence[Mapping[str, Any]], label: str, seed: int) -> list[float]:
    """Action-space times: the longest run's first two cycle starts and its second's end.

    As the paper's 21, 31 and 40 s (passing reciprocated in 21-31 and 31-40 s);
    without a reciprocated run, 21, 31 and 40 s within the session.
    """
    for r in results:
        if r["label"] != label or r["seed"] != seed:
            continue
        cycles = (r.get("longest_run") or {}).get("cycles")
        if cycles:
            return [round(cycles[0][0], 1), round(cycles[1][0], 1), round(cycles[1][1], 1)]
        sim = float(r["sim_s"])
        return [t for t in (21.0, 31.0, 40.0) if t < sim] or [sim / 2]
    return [21.0, 31.0, 40.0]

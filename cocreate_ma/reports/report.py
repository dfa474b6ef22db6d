"""A study's report: ``report.md`` and a self-contained ``report.html``.

:func:`study_markdown` writes any study's table, tests and figures;
:func:`to_html` turns that markdown (headings, paragraphs, lists, tables,
images) into one HTML file with the figures embedded, so it can be mailed or
opened anywhere.
"""

from __future__ import annotations

import base64
import html
import re
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from cocreate_ma.studies import analyses, table
from cocreate_ma.studies.definition import Study


def study_markdown(
    study: Study,
    tables: Mapping[str, Any],
    meta: Mapping[str, Any],
    figures: Mapping[str, Sequence[str]],
    failed: Sequence[Mapping[str, Any]] = (),
) -> str:
    """A study's report as markdown.

    Args:
        study: The study.
        tables: ``rows``, ``analyses``, ``games``, ``representatives`` and
            ``n_sessions`` (:func:`cocreate_ma.reports.study_report.analyse`).
        meta: ``command`` and ``workers_text`` (and ``duration_s`` if replaced).
        figures: Section title -> image paths (relative to the report).
        failed: The failed sessions (``index``, ``error``).
    """
    lines = [
        f"# {study.title or study.description or 'Study ' + study.id}",
        "",
        f"Study: `{study.source}`  ",
        f"Command: `{meta['command']}`  ",
        f"Sessions: {tables['n_sessions']} finished"
        + (f", {len(failed)} failed" if failed else "")
        + f"; {meta.get('workers_text', '')}",
        "",
        *_duration_note(meta),
        "Every number below is computed from `results.jsonl` in this directory "
        "(the same command with `--resume` recomputes it without running anything)"
        + (
            "; the figures of single sessions come from the runs under `sessions/`."
            if study.representatives
            else "."
        ),
        "",
        "## Reciprocated interactions per cell",
        "",
        table.markdown(study, tables["rows"], tables["games"]),
    ]
    described = [r for r in tables["rows"] if r.get("description")]
    if described:
        lines += ["", "Cells:"]
        lines += [f"- **{r['cell']}**: {r['description']} (`{r['scenario']}`)." for r in described]
    skipped = sorted({s for r in tables.get("skipped", []) for s in r})
    if skipped:
        lines += ["", "Detector plugins that failed (their games were not counted there):"]
        lines += [f"- {s}" for s in skipped]
    text = analyses.markdown(tables["analyses"])
    if text:
        lines += ["", "## Tests across cells", "", text]
    if figures:
        lines += ["", "## Figures", ""]
    reps = tables.get("representatives", {})
    for section, paths in figures.items():
        lines += [f"### {section}", ""]
        label = section.split(": ", 1)[-1]
        if label in reps:
            r = reps[label]
            lines += [f"Seed {r['seed']} ({r['scenario']}), chosen as {r['why']}.", ""]
        lines += [f"![{Path(p).stem}]({p})" for p in paths] + [""]
    if failed:
        lines += ["## Failed sessions", ""]
        lines += [f"- job {f['index']}: {f['error']}" for f in failed]
    return "\n".join(lines) + "\n"


def _duration_note(meta: Mapping[str, Any]) -> list[str]:
    if not meta.get("duration_s"):
        return []
    return [
        f"**Every session ran {meta['duration_s']:g} s**, not the study's own durations: "
        "a quick look, not its design.",
        "",
    ]


def to_html(markdown: str, base: Path, title: str = "report") -> str:
    """The markdown of :func:`study_markdown` as one HTML page; images read from ``base``."""
    out = [
        "<!doctype html><html><head><meta charset='utf-8'>",
        f"<title>{html.escape(title)}</title><style>body{{font-family:sans-serif;"
        "max-width:1200px;margin:auto}table{border-collapse:collapse;font-size:12px}"
        "td,th{border:1px solid #ccc;padding:2px 6px}img{max-width:100%}</style></head><body>",
    ]
    in_list = False
    rows: list[str] = []
    for line in [*markdown.splitlines(), ""]:
        if line.startswith("|"):
            if not set(line) <= set("|-"):
                cells = [c.strip() for c in line.strip("|").split("|")]
                tag = "th" if not rows else "td"
                rows.append("<tr>" + "".join(f"<{tag}>{_inline(c)}</{tag}>" for c in cells))
            continue
        if rows:
            out.append("<table>" + "</tr>".join(rows) + "</tr></table>")
            rows = []
        if in_list and not line.startswith("- "):
            out.append("</ul>")
            in_list = False
        image = re.fullmatch(r"!\[(.*)\]\((.*)\)", line)
        if image:
            out.append(_image(base / image.group(2), image.group(1)))
        elif line.startswith("#"):
            level = len(line) - len(line.lstrip("#"))
            out.append(f"<h{level}>{_inline(line[level:].strip())}</h{level}>")
        elif line.startswith("- "):
            if not in_list:
                out.append("<ul>")
                in_list = True
            out.append(f"<li>{_inline(line[2:])}</li>")
        elif line.strip():
            out.append(f"<p>{_inline(line)}</p>")
    out.append("</body></html>")
    return "\n".join(out) + "\n"


def _inline(text: str) -> str:
    text = html.escape(text.rstrip())
    text = re.sub(r"`([^`]+)`", r"<code>\1</code>", text)
    return re.sub(r"\*\*([^*]+)\*\*", r"<b>\1</b>", text)


def _image(path: Path, alt: str) -> str:
    if not path.exists():
        return f"<p>(missing figure {html.escape(str(path))})</p>"
    data = base64.b64encode(path.read_bytes()).decode("ascii")
    return f"<p><img alt='{html.escape(alt)}' src='data:image/png;base64,{data}'></p>"

"""The paper study's report: ``report.md`` and a self-contained ``report.html``.

:func:`paper_markdown` formats :func:`cocreate_ma.studies.paper_study.analyse`'s
numbers; :func:`to_html` turns that markdown (headings, paragraphs, lists,
tables, images) into one HTML file with the figures embedded, so it can be
mailed or opened anywhere.
"""

from __future__ import annotations

import base64
import html
import math
import re
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from cocreate_ma.studies.cocreation import GAMES

#: What every column of the study tables means (the CLI's --help says the same).
COLUMNS = {
    "n": "sessions in the condition",
    "passing ... complementary, any": (
        "sessions in which the game (any game) was reciprocated, i.e. its cycle "
        "repeated at least twice in a row; [95% Wilson interval]; in brackets after "
        "'shift', the same count on the time-shift surrogate of the same sessions "
        "(each seat's record kept, their coupling in time destroyed: chance)"
    ),
    "paper": "the paper's count of participants (sessions) with that game, of its n",
    "mean max cycles": (
        "per session the longest run of any game, in cycles (1 = done once, not reciprocated),"
        " averaged over the condition's sessions"
    ),
    "other games": (
        "in the emergence study: sessions that reciprocated some game other than the scenario's own"
    ),
    "distinct actions": "how many of the agent's 125 grid actions it chose at least once",
    "entropy": "entropy (bits) of the agent's chosen actions over the session",
    "ball out": "mean fraction of the session the ball was out of everyone's play",
}


def _cell(cell: Mapping[str, Any], n: int, paper: Mapping[str, int] | None, game: str) -> str:
    lo, hi = cell["ci95"]
    text = f"{cell['k']}/{n} [{lo:.2f}-{hi:.2f}]"
    if cell["n_shifted"]:
        text += f" shift {cell['shifted']}"
    if paper is not None:
        text += f" · paper {paper.get(game, 0)}/{paper['n']}"
    return text


def paper_markdown(
    analysis: Mapping[str, Any],
    meta: Mapping[str, Any],
    figures: Mapping[str, Sequence[str]],
    failed: Sequence[Mapping[str, Any]] = (),
) -> str:
    """The report as markdown; ``figures`` maps a section title to image paths (relative)."""
    lines = [
        "# The paper's study, simulated",
        "",
        f"Command: `{meta['command']}`  ",
        f"Sessions: {analysis['n_sessions']} finished"
        + (f", {len(failed)} failed" if failed else "")
        + f"; participants per condition N = {meta['participants']}, first seed "
        f"{meta['first_seed']}; {meta.get('workers_text', '')}",
        "",
        *_duration_note(meta),
        "Every number below is computed from `results.jsonl` in this directory "
        "(`cocreate study paper --out DIR --resume` recomputes it without running "
        "anything); the figures of single sessions come from the runs under `sessions/`.",
        "",
        "## Reciprocated interactions per condition and game",
        "",
        "| condition | n | " + " | ".join((*GAMES, "any")) + " | mean max cycles "
        "| distinct actions | entropy (bits) | ball out |",
        "|" + "---|" * (len(GAMES) + 7),
    ]
    for row in analysis["table"]:
        cells = [_cell(row[g], row["n"], row["paper"], g) for g in (*GAMES, "any")]
        lines.append(
            f"| {row['condition']}: {row['what']} | {row['n']} | " + " | ".join(cells) + " | "
            f"{row['mean_max_cycles']:.2f} | {row['distinct_actions']:.1f} | "
            f"{row['entropy_bits']:.2f} | {row['out_of_play']:.0%} |"
        )
    lines += ["", "Columns:"]
    lines += [f"- **{k}**: {v}." for k, v in COLUMNS.items() if k != "other games"]
    fisher = analysis["fisher"]
    if fisher:
        lines += ["", "## Fast against slow habituation (condition 2 vs 3)", ""]
        lines += [
            "One-sided Fisher exact test that fast reciprocates more often than slow.",
            "",
            "| game | simulated fast | simulated slow | p | paper fast | paper slow | paper p |",
            "|---|---|---|---|---|---|---|",
        ]
        for game, f in fisher.items():
            a, n1, b, n2 = f["simulated"]
            pa, pn1, pb, pn2 = f["paper"]
            lines.append(
                f"| {game} | {a}/{n1} | {b}/{n2} | {_p(f['p'])} | {pa}/{pn1} | {pb}/{pn2} | "
                f"{_p(f['p_paper'])} |"
            )
    sc = analysis["second_cycle"]
    lines += [
        "",
        '## "The second cycle is more ruled, with smaller prediction error"',
        "",
        f"Over all {sc['runs']} reciprocated (session, game) runs with the agent's values, "
        "all conditions: the change from cycle 1 to cycle 2 of the cycle's mean ruled and "
        "prediction error, summed over the rule types (one-sided sign test; ties left out).",
        "",
        f"- ruled higher in cycle 2: {sc['more_ruled']['k']} of {sc['more_ruled']['m']} "
        f"(p = {_p(sc['more_ruled']['p'])})",
        f"- prediction error lower in cycle 2: {sc['less_error']['k']} of "
        f"{sc['less_error']['m']} (p = {_p(sc['less_error']['p'])})",
    ]
    ent = analysis["entropy"]
    lines += [
        "",
        '## "Slow habituation repeats the same actions"',
        "",
        "The agent's action entropy over a session and its distinct actions, condition 2 "
        "(fast) against 3 (slow); p: one-sided Mann-Whitney U that fast is higher.",
        "",
        "| measure | fast mean (min-max) | slow mean (min-max) | p |",
        "|---|---|---|---|",
    ]
    for key, label in (("entropy_bits", "entropy (bits)"), ("distinct", "distinct actions")):
        f, s = ent[key]["fast"], ent[key]["slow"]
        lines.append(
            f"| {label} | {f['mean']:.2f} ({f['min']:.2f}-{f['max']:.2f}) | "
            f"{s['mean']:.2f} ({s['min']:.2f}-{s['max']:.2f}) | {_p(ent[key]['p'])} |"
        )
    lines += ["", "## Figures", ""]
    reps = analysis["representatives"]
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
        f"**Every session ran {meta['duration_s']:g} s**, not the conditions' own durations: "
        "a quick look, not the paper's design.",
        "",
    ]


def _p(p: float) -> str:
    return "-" if p is None or (isinstance(p, float) and math.isnan(p)) else f"{p:.3g}"


def to_html(markdown: str, base: Path, title: str = "report") -> str:
    """The markdown of :func:`paper_markdown` as one HTML page; images read from ``base``."""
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

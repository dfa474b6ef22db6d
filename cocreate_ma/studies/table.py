"""A study's table: one row per cell, its columns given by the study's named measures.

Each measure of :data:`MEASURES` turns a cell's sessions into columns of the
row (JSON-ready) and into text cells of the markdown table, and says in one
sentence what its columns mean (the report's legend). The game columns come
from the sessions themselves: every detector that ran, bundled or plugin, in
the registry's order.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from cocreate_ma.studies.result import SessionResult
from cocreate_ma.studies.stats import mcnemar_greater, wilson

if TYPE_CHECKING:
    from cocreate_ma.studies.definition import Cell, Study

__all__ = ["MEASURES", "Measure", "games_of", "markdown", "tabulate"]

Group = Sequence[SessionResult]


def games_of(results: Sequence[SessionResult]) -> list[str]:
    """Every game of the sessions, in the order the registry ran them."""
    return list(dict.fromkeys(g for r in results for g in r.games))


def measured(group: Group, game: str) -> list[SessionResult]:
    """The sessions in which ``game`` was looked for (every session for ``"any"``)."""
    return [r for r in group if game == "any" or game in r.games]


def count(group: Group, game: str, reference: Mapping[str, int] | None = None) -> dict[str, Any]:
    """A game's (or ``"any"``'s) count in a cell, with its interval and chance baseline.

    The baseline counts the sessions long enough to shift, each paired with
    its own time-shift surrogate (exact one-sided McNemar p). A game counts
    only the sessions whose detector ran (``n``): a plugin that failed on a
    session measured nothing there.
    """
    group = measured(group, game)
    n = len(group)
    k = sum(r.reciprocated(game) for r in group)
    paired = [r for r in group if r.games_shifted is not None]
    observed = [r.reciprocated(game) for r in paired]
    shifted = [bool(r.shifted(game)) for r in paired]
    out: dict[str, Any] = {
        "k": k,
        "n": n,
        "ci95": list(wilson(k, n)),
        "shifted": sum(shifted),
        "n_shifted": len(paired),
        "p_vs_shifted": mcnemar_greater(observed, shifted) if paired else math.nan,
    }
    if reference is not None:
        out["reference"] = reference.get(game, 0)
    return out


def count_text(
    c: Mapping[str, Any], n: int, reference: Mapping[str, int] | None, full: bool = True
) -> str:
    """``k/n [lo-hi] shift s (p=..) · ref k/n``; without ``full``, no interval and no p."""
    lo, hi = c["ci95"]
    n = c.get("n", n)
    text = f"{c['k']}/{n} [{lo:.2f}-{hi:.2f}]" if full else f"{c['k']}/{n}"
    if c["n_shifted"]:
        text += f" shift {c['shifted']}"
        text += f" (p={c['p_vs_shifted']:.2g})" if full else ""
    if reference is not None and "n" in reference:
        text += f" · ref {c.get('reference', 0)}/{reference['n']}"
    return text


@dataclass(frozen=True)
class Measure:
    """A named group of table columns.

    Attributes:
        legend: What the columns mean, one sentence.
        headers: The games -> the markdown column headers.
        columns: (cell's sessions, the cell, the games) -> the row's columns.
        text: (row, the games) -> the markdown cells, one per header.
    """

    legend: str
    headers: Callable[[Sequence[str]], list[str]]
    columns: Callable[[Group, Cell, Sequence[str]], dict[str, Any]]
    text: Callable[[Mapping[str, Any], Sequence[str]], list[str]]


def _mean(values: Any) -> float:
    values = [v for v in values if v is not None and v == v]  # drop missing and NaN
    return sum(values) / len(values) if values else math.nan


def _second_cycle(group: Group, cell: Cell, prefix: str, sign: int) -> list[int]:
    """``[k, m]``: of ``m`` sessions with a decided change of ``prefix``, ``k`` moved by ``sign``.

    A session's change is that of its cell's own game, or else of the first
    game (registry order) reciprocated with the agent's values; a change of
    exactly 0 counts for neither side.
    """
    k = m = 0
    for r in group:
        games = [cell.game] if cell.game else list(r.games)
        changes = [r.games[g].change(prefix) for g in games if g in r.games]
        change = next((c for c in changes if c is not None), None)
        if change:
            m += 1
            k += sign * change > 0
    return [k, m]


def _fraction(pair: Sequence[int]) -> str:
    k, m = pair
    return f"{k}/{m}" if m else "-"


def _own_game(group: Group, cell: Cell, games: Sequence[str]) -> dict[str, Any]:
    game = cell.game or ""
    group = measured(group, game)
    n = len(group)
    k = sum(r.reciprocated(game) for r in group)
    return {
        "own_game": {
            "game": game,
            "k": k,
            "n": n,
            "fraction": k / n if n else math.nan,
            "ci95": list(wilson(k, n)),
            "mean_max_cycles": _mean(r.games[game].max_cycles for r in group if game in r.games),
            "other_games": sum(
                any(o.reciprocated for g, o in r.games.items() if g != game) for r in group
            ),
        }
    }


def _own_text(row: Mapping[str, Any], games: Sequence[str]) -> list[str]:
    o = row["own_game"]
    lo, hi = o["ci95"]
    return [
        o["game"],
        f"{o['k']}/{o['n']} [{lo:.2f}-{hi:.2f}]",
        f"{o['mean_max_cycles']:.2f}",
        str(o["other_games"]),
    ]


def _exploration(group: Group, cell: Cell, games: Sequence[str]) -> dict[str, Any]:
    seat0 = [r.actions[0] for r in group if r.actions]
    by_s: dict[str, list[float]] = {}
    for stats in seat0:
        for t, k in (stats.get("distinct_by_s") or {}).items():
            by_s.setdefault(t, []).append(k)
    windows = zip(*(s.get("entropy_bits_per_window") or [] for s in seat0), strict=False)
    return {
        "distinct_by_s": {t: [min(v), sum(v) / len(v), max(v)] for t, v in by_s.items()},
        "entropy_bits_per_window": [sum(w) / len(w) for w in windows],
    }


def _exploration_text(row: Mapping[str, Any], games: Sequence[str]) -> list[str]:
    by_s = row["distinct_by_s"]
    distinct = ", ".join(f"{t} s: {v[1]:.1f} ({v[0]:g}-{v[2]:g})" for t, v in by_s.items())
    windows = " ".join(f"{e:.2f}" for e in row["entropy_bits_per_window"])
    return [distinct or "-", windows or "-"]


#: Every measure a study may name (a study's table has its measures' columns in its order).
MEASURES: dict[str, Measure] = {
    "any": Measure(
        "any game: sessions with some game reciprocated (its cycle repeated at least twice in "
        "a row), of n, [95% Wilson interval]; shift: the same on each session's time-shift "
        "surrogate (each seat's record kept, their coupling in time destroyed: chance), with "
        "the exact one-sided McNemar p of the session against its own surrogate; ref: the "
        "reference count (e.g. the paper's), of its n",
        lambda games: ["any game"],
        lambda group, cell, games: {"any": count(group, "any", cell.reference)},
        lambda row, games: [count_text(row["any"], row["n"], row.get("reference"))],
    ),
    "games": Measure(
        "one column per game: sessions that reciprocated it, of n, and shift and ref as for "
        "any game (the interval and p in table.json)",
        lambda games: list(games),
        lambda group, cell, games: {"games": {g: count(group, g, cell.reference) for g in games}},
        lambda row, games: [
            count_text(row["games"][g], row["n"], row.get("reference"), full=False) for g in games
        ],
    ),
    "own_game": Measure(
        "game: the cell's own game; reciprocated: sessions that reciprocated it [95% Wilson "
        "interval]; its mean max cycles: its longest run per session, in cycles (1 = done "
        "once), averaged; other games: sessions that reciprocated some other game",
        lambda games: ["game", "reciprocated", "its mean max cycles", "other games"],
        _own_game,
        _own_text,
    ),
    "cycles": Measure(
        "mean max cycles: per session the longest run of any game, in cycles, averaged",
        lambda games: ["mean max cycles"],
        lambda group, cell, games: {"mean_max_cycles": _mean(r.max_cycles() for r in group)},
        lambda row, games: [f"{row['mean_max_cycles']:.2f}"],
    ),
    "actions": Measure(
        "distinct actions: how many of its grid actions seat 0 chose at least once (mean; "
        "'nan' for players that report none); entropy: of its chosen actions (bits, mean)",
        lambda games: ["distinct actions", "entropy (bits)"],
        lambda group, cell, games: {
            "distinct_actions": _mean(r.actions[0]["distinct"] for r in group if r.actions),
            "entropy_bits": _mean(r.actions[0]["entropy_bits"] for r in group if r.actions),
        },
        lambda row, games: [f"{row['distinct_actions']:.1f}", f"{row['entropy_bits']:.2f}"],
    ),
    "out_of_play": Measure(
        "ball out of play: mean and max share of the session the ball was out of everyone's play",
        lambda games: ["ball out of play (mean, max)"],
        lambda group, cell, games: {
            "out_of_play": {
                "mean": _mean(r.diagnose["ball"]["out_of_play_fraction"] for r in group),
                "max": max(r.diagnose["ball"]["out_of_play_fraction"] for r in group),
            }
        },
        lambda row, games: [f"{row['out_of_play']['mean']:.1%}, {row['out_of_play']['max']:.1%}"],
    ),
    "second_cycle": Measure(
        "2nd cycle ruled up / error down: of the sessions with a reciprocated game and the "
        "agent's values (the cell's own game if it has one), in how many the second cycle's "
        "ruled (prediction error), summed over the rule types, was higher (lower) than the first's",
        lambda games: ["2nd cycle ruled up", "2nd cycle error down"],
        lambda group, cell, games: {
            "second_more_ruled": _second_cycle(group, cell, "ruled", +1),
            "second_less_error": _second_cycle(group, cell, "pred_error", -1),
        },
        lambda row, games: [
            _fraction(row["second_more_ruled"]),
            _fraction(row["second_less_error"]),
        ],
    ),
    "exploration": Measure(
        "distinct actions by time: seat 0's distinct actions among its decisions before each "
        "time, mean (min-max) over the cell's sessions; entropy per window: of its actions in "
        "consecutive windows of 30 decisions (bits, mean over sessions)",
        lambda games: ["distinct actions by time", "entropy per 30-decision window"],
        _exploration,
        _exploration_text,
    ),
}


def tabulate(study: Study, results: Sequence[SessionResult]) -> list[dict[str, Any]]:
    """One row per cell that has sessions, in the study's cell order."""
    games = games_of(results)
    by: dict[str, list[SessionResult]] = {}
    for r in results:
        by.setdefault(r.label, []).append(r)
    rows = []
    for name, cell in study.cells.items():
        group = by.get(name)
        if not group:
            continue
        row: dict[str, Any] = {"cell": name, "scenario": cell.scenario, "n": len(group)}
        if cell.description:
            row["description"] = cell.description
        if cell.reference is not None:
            row["reference"] = dict(cell.reference)
        for measure in study.measures:
            row |= MEASURES[measure].columns(group, cell, games)
        rows.append(row)
    return rows


def markdown(study: Study, rows: Sequence[Mapping[str, Any]], games: Sequence[str]) -> str:
    """The table, one line per row, and the legend of its columns."""
    headers = ["cell", "n"] + [h for m in study.measures for h in MEASURES[m].headers(games)]
    lines = ["| " + " | ".join(headers) + " |", "|" + "---|" * len(headers)]
    for row in rows:
        cells = [str(row["cell"]), str(row["n"])]
        cells += [t for m in study.measures for t in MEASURES[m].text(row, games)]
        lines.append("| " + " | ".join(cells) + " |")
    lines += ["", "Columns: n = sessions in the cell;"]
    lines += [f"- {MEASURES[m].legend}." for m in study.measures]
    return "\n".join(lines)

"""A study's tests across cells: contrasts of rates, the second-cycle claim, entropy.

Each analysis a study names (``[[analyses]]`` in its file) is computed from
the sessions alone by :func:`analyse` and written by :func:`markdown`:

- ``contrast``: one-sided Fisher exact tests that cell ``higher``
  reciprocates more often than cell ``lower``, for ``any`` game or each of
  ``games``; with both cells' reference counts, the same test on those.
- ``second_cycle``: the claim "the second cycle is more ruled, with smaller
  prediction error": each (session, game) with a reciprocated run and the
  agent's values counts once, its cycle-2-minus-cycle-1 change summed over
  the rule types; a one-sided sign test (ties left out), over ``cells`` or all.
- ``entropy``: the claim "slow habituation repeats the same actions": seat
  0's action entropy and distinct actions per session, one-sided
  Mann-Whitney U that ``higher`` has the larger.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING, Any

from cocreate_ma.studies.result import SessionResult
from cocreate_ma.studies.stats import fisher_greater, mannwhitney_greater, sign_test
from cocreate_ma.studies.table import measured

if TYPE_CHECKING:
    from cocreate_ma.studies.definition import Analysis, Study

__all__ = ["KINDS", "analyse", "markdown"]

KINDS = ("contrast", "second_cycle", "entropy")


def analyse(
    study: Study, results: Sequence[SessionResult], games: Sequence[str]
) -> list[dict[str, Any]]:
    """Every analysis of the study whose cells ran, in the study's order."""
    by: dict[str, list[SessionResult]] = {}
    for r in results:
        by.setdefault(r.label, []).append(r)
    out = []
    for a in study.analyses:
        if a.kind == "second_cycle":
            chosen = [r for r in results if not a.cells or r.label in a.cells]
            out.append({"kind": a.kind, **_second_cycle(chosen, games)})
        elif a.higher in by and a.lower in by:
            assert a.higher is not None and a.lower is not None
            high, low = by[a.higher], by[a.lower]
            fn = _contrast if a.kind == "contrast" else _entropy
            out.append(
                {
                    "kind": a.kind,
                    "higher": a.higher,
                    "lower": a.lower,
                    **fn(study, a, high, low, games),
                }
            )
    return out


def _contrast(
    study: Study,
    a: Analysis,
    high: Sequence[SessionResult],
    low: Sequence[SessionResult],
    games: Sequence[str],
) -> dict[str, Any]:
    refs = study.cells[a.higher or ""].reference, study.cells[a.lower or ""].reference
    out: dict[str, Any] = {}
    for game in ("any", *games) if a.games == ("each",) else a.games:
        h, lo = measured(high, game), measured(low, game)
        k1 = sum(r.reciprocated(game) for r in h)
        k2 = sum(r.reciprocated(game) for r in lo)
        row: dict[str, Any] = {
            "counts": [k1, len(h), k2, len(lo)],
            "p": fisher_greater(k1, len(h), k2, len(lo)),
        }
        if refs[0] is not None and refs[1] is not None:
            r1, r2 = refs[0].get(game, 0), refs[1].get(game, 0)
            row["reference"] = [r1, refs[0]["n"], r2, refs[1]["n"]]
            row["p_reference"] = fisher_greater(r1, refs[0]["n"], r2, refs[1]["n"])
        out[game] = row
    return {"games": out}


def _second_cycle(results: Sequence[SessionResult], games: Sequence[str]) -> dict[str, Any]:
    ruled: list[float] = []
    error: list[float] = []
    for r in results:
        for game in games:
            outcome = r.games.get(game)
            if outcome is None:
                continue
            for prefix, into in (("ruled", ruled), ("pred_error", error)):
                change = outcome.change(prefix)
                if change is not None:
                    into.append(change)
    return {
        "more_ruled": sign_test(ruled, +1),
        "less_error": sign_test(error, -1),
        "runs": len(ruled),
    }


def _entropy(
    study: Study,
    a: Analysis,
    high: Sequence[SessionResult],
    low: Sequence[SessionResult],
    games: Sequence[str],
) -> dict[str, Any]:
    def values(group: Sequence[SessionResult], key: str) -> list[float]:
        return [
            float(r.actions[0][key]) for r in group if r.actions and r.actions[0][key] is not None
        ]

    out: dict[str, Any] = {}
    for key in ("entropy_bits", "distinct"):
        h, lo = values(high, key), values(low, key)
        out[key] = {"higher": _spread(h), "lower": _spread(lo), "p": mannwhitney_greater(h, lo)}
    return out


def _spread(values: Sequence[float]) -> dict[str, float]:
    if not values:
        return {"mean": math.nan, "min": math.nan, "max": math.nan, "n": 0}
    return {
        "mean": sum(values) / len(values),
        "min": min(values),
        "max": max(values),
        "n": len(values),
    }


def p_text(p: float | None) -> str:
    """A p-value in 3 significant digits, or "-" when there is none."""
    return "-" if p is None or (isinstance(p, float) and math.isnan(p)) else f"{p:.3g}"


def markdown(analyses: Sequence[Mapping[str, Any]]) -> str:
    """The analyses as markdown sections ("" for none)."""
    lines: list[str] = []
    for a in analyses:
        if a["kind"] == "contrast":
            lines += _contrast_text(a)
        elif a["kind"] == "second_cycle":
            more, less = a["more_ruled"], a["less_error"]
            lines += [
                "",
                '### "The second cycle is more ruled, with smaller prediction error"',
                "",
                f"Over {a['runs']} reciprocated (session, game) runs with the agent's values: "
                "the change from cycle 1 to cycle 2, summed over the rule types (one-sided "
                "sign test; ties left out).",
                "",
                f"- ruled higher in cycle 2: {more['k']} of {more['m']} (p = {p_text(more['p'])})",
                f"- prediction error lower in cycle 2: {less['k']} of {less['m']} "
                f"(p = {p_text(less['p'])})",
            ]
        else:
            lines += _entropy_text(a)
    return "\n".join(lines).lstrip("\n")


def _contrast_text(a: Mapping[str, Any]) -> list[str]:
    games = a["games"]
    with_ref = any("reference" in g for g in games.values())
    lines = [
        "",
        f"### {a['higher']} > {a['lower']}",
        "",
        "One-sided Fisher exact test that the first cell reciprocates more often.",
        "",
    ]
    head = f"| game | {a['higher']} | {a['lower']} | p |"
    lines += [
        head + (f" ref {a['higher']} | ref {a['lower']} | ref p |" if with_ref else ""),
        "|---|---|---|---|" + ("---|---|---|" if with_ref else ""),
    ]
    for game, g in games.items():
        k1, n1, k2, n2 = g["counts"]
        line = f"| {game} | {k1}/{n1} | {k2}/{n2} | {p_text(g['p'])} |"
        if with_ref:
            r1, m1, r2, m2 = g.get("reference", ["-"] * 4)
            line += f" {r1}/{m1} | {r2}/{m2} | {p_text(g.get('p_reference'))} |"
        lines.append(line)
    return lines


def _entropy_text(a: Mapping[str, Any]) -> list[str]:
    lines = [
        "",
        f'### "{a["lower"]} repeats the same actions": action entropy, {a["higher"]} '
        f"against {a['lower']}",
        "",
        "Seat 0's action entropy over a session and its distinct actions; p: one-sided "
        "Mann-Whitney U that the first cell is higher.",
        "",
        f"| measure | {a['higher']} mean (min-max) | {a['lower']} mean (min-max) | p |",
        "|---|---|---|---|",
    ]
    for key, label in (("entropy_bits", "entropy (bits)"), ("distinct", "distinct actions")):
        h, lo = a[key]["higher"], a[key]["lower"]
        lines.append(
            f"| {label} | {h['mean']:.2f} ({h['min']:.2f}-{h['max']:.2f}) | "
            f"{lo['mean']:.2f} ({lo['min']:.2f}-{lo['max']:.2f}) | {p_text(a[key]['p'])} |"
        )
    return lines

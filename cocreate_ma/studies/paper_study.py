"""The paper's study, simulated: its four conditions, its table, its claims, its figures.

The conditions (paper section IV-A), each a bundled scenario whose seat 1 is
a naive participant drawn from the session's seed (``partners/naive.py``):

1. ``paper_condition_1``: an expert partner (attentive, prompt, responsive),
   fast habituation (γ = 3), 1 minute;
2. ``paper_condition_2``: N participants, fast, 3 minutes;
3. ``paper_condition_3``: N other participants, slow (γ = 1), 3 minutes;
4. ``paper_condition_4``: one participant, fast, 14 minutes;

and, unless left out, the chance baseline the paper did not run:
``random``, the participants of condition 2 with a random player in the
robot's seat. Conditions 1 and 4 were one session each in the paper; here
they run ``single`` sessions each.

Seeds, from ``first_seed`` S: condition 2 takes S .. S+N-1, condition 3
S+N .. S+2N-1 (so its participants are other people), condition 1 the next
``single`` seeds and condition 4 the ``single`` after those; the baseline
reuses condition 2's seeds (the same participants).

:func:`analyse` turns the per-session results into every number of the
report; :func:`cocreate_ma.reports.paper_report.write_report` writes ``report.md``
and ``report.html``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

from cocreate_ma.studies.cocreation import GAMES, fisher_greater
from cocreate_ma.studies.study import wilson
from cocreate_ma.studies.sweep import Job

#: Condition label -> (scenario, seat-0 override, short description).
CONDITIONS: dict[str, tuple[str, Any, str]] = {
    "1 expert": ("paper_condition_1", None, "expert partner, fast, 1 min"),
    "2 fast": ("paper_condition_2", None, "participants, fast (γ = 3), 3 min"),
    "3 slow": ("paper_condition_3", None, "other participants, slow (γ = 1), 3 min"),
    "4 long": ("paper_condition_4", None, "one participant, fast, 14 min"),
    "random": ("paper_condition_2", ("random", {}), "condition 2's participants, random player"),
}

#: The paper's outcome, read from its section IV-B: sessions (participants)
#: per condition, and in how many each game was reciprocated. Condition 4's
#: "slightly different interaction performed six times" is no named game.
PAPER: dict[str, dict[str, int]] = {
    "1 expert": {"n": 1, "passing": 1, "drop_take": 1, "any": 1},
    "2 fast": {"n": 5, "drop_take": 2, "rolling": 1, "feint": 1, "any": 4},
    "3 slow": {"n": 5, "complementary": 1, "any": 1},
    "4 long": {"n": 1, "passing": 1, "any": 1},
}


def seeds(participants: int, first_seed: int = 0, single: int = 1) -> dict[str, list[int]]:
    """Condition -> its seeds (see the module docstring)."""
    s, n = first_seed, participants
    fast = list(range(s, s + n))
    return {
        "1 expert": list(range(s + 2 * n, s + 2 * n + single)),
        "2 fast": fast,
        "3 slow": list(range(s + n, s + 2 * n)),
        "4 long": list(range(s + 2 * n + single, s + 2 * n + 2 * single)),
        "random": fast,
    }


def jobs(
    participants: int,
    first_seed: int = 0,
    single: int = 1,
    baseline: bool = True,
    agent: Mapping[str, Any] | None = None,
    duration_s: float | None = None,
) -> list[Job]:
    """One job per (condition, seed).

    ``agent`` keywords go to every agent seat; ``duration_s`` replaces every
    condition's own duration (a quick look, no longer the paper's design).
    """
    out = []
    for label, condition_seeds in seeds(participants, first_seed, single).items():
        if label == "random" and not baseline:
            continue
        scenario, seat0, _ = CONDITIONS[label]
        if seat0 is None and agent:
            seat0 = ("cocreation_agent", {**_agent_preset(scenario), **agent})
        out += [
            Job(scenario, s, label=label, duration_s=duration_s, seats=(seat0, None))
            for s in condition_seeds
        ]
    return out


def _agent_preset(scenario_name: str) -> dict[str, Any]:
    from cocreate_ma import scenario

    return dict(scenario.load(scenario_name).seats[0].params)


def _any(result: Mapping[str, Any]) -> bool:
    return any(v["reciprocated"] for v in result["games"].values())


def analyse(results: Sequence[Mapping[str, Any]]) -> dict[str, Any]:
    """Every number of the report, from the per-session results.

    Returns:
        ``table``: per condition, n and per game (and ``any``) the count, its
        95 % Wilson interval and the time-shift baseline count, beside the
        paper's; ``fisher``: fast against slow, simulated and paper;
        ``second_cycle``: the claim over all reciprocated runs; ``entropy``:
        fast against slow; ``representatives``: per condition, the chosen
        session and why.
    """
    by: dict[str, list[Mapping[str, Any]]] = {}
    for r in results:
        by.setdefault(r["label"], []).append(r)
    table = []
    for label in CONDITIONS:
        group = by.get(label, [])
        if not group:
            continue
        n = len(group)
        row: dict[str, Any] = {"condition": label, "what": CONDITIONS[label][2], "n": n}
        for game in (*GAMES, "any"):
            k = sum(_any(r) if game == "any" else r["games"][game]["reciprocated"] for r in group)
            shifted = [r["games_shifted"] for r in group if r.get("games_shifted") is not None]
            k_shift = sum(any(s.values()) if game == "any" else s[game] for s in shifted)
            row[game] = {
                "k": k,
                "ci95": list(wilson(k, n)),
                "shifted": k_shift,
                "n_shifted": len(shifted),
            }
        row["mean_max_cycles"] = _mean(
            max(v["max_cycles"] for v in r["games"].values()) for r in group
        )
        row["distinct_actions"] = _mean(r["actions"][0]["distinct"] for r in group)
        row["entropy_bits"] = _mean(r["actions"][0]["entropy_bits"] for r in group)
        row["out_of_play"] = _mean(r["diagnose"]["ball"]["out_of_play_fraction"] for r in group)
        row["paper"] = PAPER.get(label)
        table.append(row)
    return {
        "table": table,
        "fisher": _fisher(table),
        "second_cycle": second_cycle(results),
        "entropy": entropy(by.get("2 fast", []), by.get("3 slow", [])),
        "representatives": {label: representative(group) for label, group in by.items()},
        "n_sessions": len(results),
    }


def _fisher(table: Sequence[Mapping[str, Any]]) -> dict[str, Any]:
    rows = {r["condition"]: r for r in table}
    if "2 fast" not in rows or "3 slow" not in rows:
        return {}
    fast, slow = rows["2 fast"], rows["3 slow"]
    out = {}
    for game in ("any", *GAMES):
        p_paper = PAPER["2 fast"].get(game, 0), PAPER["3 slow"].get(game, 0)
        out[game] = {
            "simulated": [fast[game]["k"], fast["n"], slow[game]["k"], slow["n"]],
            "p": fisher_greater(fast[game]["k"], fast["n"], slow[game]["k"], slow["n"]),
            "paper": [p_paper[0], 5, p_paper[1], 5],
            "p_paper": fisher_greater(p_paper[0], 5, p_paper[1], 5),
        }
    return out


def second_cycle(results: Sequence[Mapping[str, Any]]) -> dict[str, Any]:
    """The claim "the second cycle is more ruled, with smaller prediction error", tested.

    Each (session, game) with a reciprocated run and agent values counts
    once: its first such run's cycle-2-minus-cycle-1 change of ruled and of
    prediction error, each summed over the rule types. A change of exactly
    0 counts for neither side. p: one-sided sign test (binomial, 1/2).
    """
    from scipy.stats import binomtest

    ruled: list[float] = []
    error: list[float] = []
    for r in results:
        for game in GAMES:
            cell = r["games"][game]
            diffs = cell.get("second_vs_first") if cell["reciprocated"] else None
            if not diffs:
                continue
            for prefix, into in (("ruled", ruled), ("pred_error", error)):
                values = [v for k, v in diffs.items() if k.startswith(prefix) and v is not None]
                if values:
                    into.append(sum(values))

    def test(changes: list[float], sign: int) -> dict[str, Any]:
        hits = sum(sign * c > 0 for c in changes)
        decided = sum(c != 0 for c in changes)
        p = binomtest(hits, decided, 0.5, alternative="greater").pvalue if decided else math.nan
        return {"k": hits, "m": decided, "p": float(p)}

    return {"more_ruled": test(ruled, +1), "less_error": test(error, -1), "runs": len(ruled)}


def entropy(fast: Sequence[Mapping[str, Any]], slow: Sequence[Mapping[str, Any]]) -> dict[str, Any]:
    """The claim "slow habituation repeats the same actions": seat 0's entropy, fast vs slow.

    Per session, the entropy (bits) of the agent's chosen actions over the
    whole session, and its distinct actions; p: one-sided Mann-Whitney U
    that fast has the higher entropy.
    """
    from scipy.stats import mannwhitneyu

    def values(group: Sequence[Mapping[str, Any]], key: str) -> list[float]:
        return [float(r["actions"][0][key]) for r in group if r["actions"][0][key] is not None]

    out: dict[str, Any] = {}
    for key in ("entropy_bits", "distinct"):
        f, s = values(fast, key), values(slow, key)
        p = mannwhitneyu(f, s, alternative="greater").pvalue if f and s else math.nan
        out[key] = {"fast": _spread(f), "slow": _spread(s), "p": float(p)}
    return out


def _spread(values: Sequence[float]) -> dict[str, float]:
    if not values:
        return {"mean": math.nan, "min": math.nan, "max": math.nan, "n": 0}
    return {"mean": sum(values) / len(values), "min": min(values), "max": max(values),
            "n": len(values)}  # fmt: skip


def representative(group: Sequence[Mapping[str, Any]]) -> dict[str, Any]:
    """The session of a condition whose figures the report shows, and why.

    The session with the longest reciprocated run of any game (most cycles;
    ties: the lowest seed); with none reciprocated, the lowest seed.
    """
    best = max(
        group,
        key=lambda r: (max(v["max_cycles"] for v in r["games"].values()) * _any(r), -r["seed"]),
    )
    cycles = max(v["max_cycles"] for v in best["games"].values())
    if _any(best):
        game = max(best["games"], key=lambda g: best["games"][g]["max_cycles"])
        why = f"the longest reciprocated run: {game}, {cycles} cycles (ties: lowest seed)"
    else:
        why = "no session reciprocated a game: the lowest seed"
    return {"seed": best["seed"], "scenario": best["scenario"], "why": why}


def _mean(values: Any) -> float:
    values = [v for v in values if v is not None and v == v]
    return sum(values) / len(values) if values else math.nan


def session_dir(label: str, seed: int) -> str:
    """Where the study keeps a recorded session, relative to its directory."""
    return f"sessions/{label.replace(' ', '_')}-seed{seed}"

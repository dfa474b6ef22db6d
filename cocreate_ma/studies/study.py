"""Emergence, measured: how often each game is reciprocated, against baselines.

For each bundled game scenario (the co-creation agent in seat 0 and the
game's matching partner in seat 1), seat 0 is filled in turn by:

- ``agent_fast``: the co-creation agent, gamma = 3 (the paper's faster habituation);
- ``agent_slow``: the co-creation agent, gamma = 1;
- ``no_habituation``: the agent with habituation switched off (baseline);
- ``random``: a random action of the agent's grid every second (baseline).

Every cell runs the same seeds; a session counts when the game was
reciprocated (its cycle repeated at least twice in a row). The table gives
the count, the fraction and a 95 % Wilson interval, and, as the paper
compared them, how often the agent's second cycle was more predictable than
its first: of the reciprocated sessions with agent values, in how many the
ruled of the second cycle (summed over the rule types) was higher, and in
how many its prediction error (summed likewise) was lower.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from typing import Any

from cocreate_ma.studies.sweep import Job, SeatOverride, run_jobs

#: Game -> the bundled scenario that pairs the agent with its matching partner.
GAME_SCENARIOS: dict[str, str] = {
    "passing": "ball_passing",
    "rolling": "rolling",
    "drop_take": "drop_take",
    "feint": "feint",
    "complementary": "complementary",
}

#: Condition -> who sits in seat 0.
CONDITIONS: dict[str, SeatOverride] = {
    "agent_fast": ("cocreation_agent", {"preset": "fast"}),
    "agent_slow": ("cocreation_agent", {"preset": "slow"}),
    "no_habituation": ("no_habituation_agent", {}),
    "random": ("random", {}),
}


def wilson(k: int, n: int, z: float = 1.96) -> tuple[float, float]:
    """95 % Wilson score interval of a proportion k / n."""
    if n == 0:
        return (math.nan, math.nan)
    p = k / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    return (max(0.0, centre - half), min(1.0, centre + half))


def jobs(
    seeds: Sequence[int],
    duration_s: float,
    games: Sequence[str] = tuple(GAME_SCENARIOS),
    conditions: Mapping[str, SeatOverride] | None = None,
) -> list[Job]:
    """One job per (game, condition, seed)."""
    conditions = dict(CONDITIONS if conditions is None else conditions)
    return [
        Job(GAME_SCENARIOS[g], seed, label=f"{g}/{c}", duration_s=duration_s, seats=(seat0, None))
        for g in games
        for c, seat0 in conditions.items()
        for seed in seeds
    ]


def tabulate(results: Sequence[Mapping[str, Any]]) -> list[dict[str, Any]]:
    """One row per (game, condition): n, reciprocated count, fraction, interval."""
    cells: dict[tuple[str, str], list[Mapping[str, Any]]] = {}
    for r in results:
        game, condition = r["label"].split("/")
        cells.setdefault((game, condition), []).append(r)
    rows = []
    for (game, condition), group in cells.items():
        k = sum(bool(r["games"][game]["reciprocated"]) for r in group)
        n = len(group)
        low, high = wilson(k, n)
        rows.append(
            {
                "game": game,
                "condition": condition,
                "n": n,
                "reciprocated": k,
                "fraction": k / n,
                "ci95": [low, high],
                "mean_max_cycles": sum(r["games"][game]["max_cycles"] for r in group) / n,
                "other_games": sum(
                    any(v["reciprocated"] for g, v in r["games"].items() if g != game)
                    for r in group
                ),
                "distinct_actions": _mean(r["actions"][0]["distinct"] for r in group),
                "second_more_ruled": _second_cycle(group, game, "ruled", +1),
                "second_less_error": _second_cycle(group, game, "pred_error", -1),
            }
        )
    return rows


def _second_cycle(
    group: Sequence[Mapping[str, Any]], game: str, prefix: str, sign: int
) -> list[int]:
    """``[k, m]``: of ``m`` reciprocated sessions with values, ``k`` moved ``prefix`` by ``sign``.

    A session's change is its cycle-2-minus-cycle-1 values (``second_vs_first``)
    whose keys start with ``prefix``, summed over the rule types.
    """
    k = m = 0
    for r in group:
        cell = r["games"][game]
        diffs = cell.get("second_vs_first") if cell["reciprocated"] else None
        values = [v for key, v in (diffs or {}).items() if key.startswith(prefix) and v is not None]
        if values:
            m += 1
            k += sign * sum(values) > 0
    return [k, m]


def _mean(values: Any) -> float:
    values = [v for v in values if v is not None and v == v]  # drop missing and NaN
    return sum(values) / len(values) if values else math.nan


def markdown(rows: Sequence[Mapping[str, Any]]) -> str:
    """The emergence table, one line per cell."""
    lines = [
        "| game | seat 0 | n | reciprocated | fraction | 95% CI | mean max cycles "
        "| other games | distinct actions | 2nd cycle ruled up | 2nd cycle error down |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        up, down = (
            f"{k}/{m}" if m else "-" for k, m in (r["second_more_ruled"], r["second_less_error"])
        )
        lines.append(
            f"| {r['game']} | {r['condition']} | {r['n']} | {r['reciprocated']} | "
            f"{r['fraction']:.2f} | {r['ci95'][0]:.2f}-{r['ci95'][1]:.2f} | "
            f"{r['mean_max_cycles']:.2f} | {r['other_games']} | {r['distinct_actions']:.1f} | "
            f"{up} | {down} |"
        )
    return "\n".join(lines)


def run(
    seeds: Sequence[int],
    duration_s: float = 180.0,
    games: Sequence[str] = tuple(GAME_SCENARIOS),
    conditions: Mapping[str, SeatOverride] | None = None,
    *,
    workers: int | None = None,
    scheduler: str | None = None,
    on_result: Callable[[int, dict[str, Any]], None] | None = None,
) -> tuple[list[dict[str, Any]], list[dict[str, Any]]]:
    """Run the study; return (per-session results, table rows)."""
    results = run_jobs(
        jobs(seeds, duration_s, games, conditions),
        workers=workers,
        scheduler=scheduler,
        on_result=on_result,
    )
    return results, tabulate(results)


#: Exploration study: partner -> the scenario the agent meets it in.
EXPLORATION_PARTNERS: dict[str, SeatOverride] = {
    "still": ("still", {}),
    "responsive_passer": ("responsive_passer", {}),
}
CHECKPOINTS_S = (30, 60, 120, 180)


def exploration_stats(actions: Sequence[int], window: int = 30) -> dict[str, Any]:
    """Distinct actions at the checkpoints and action entropy (bits) per window."""
    from cocreate_ma.record.measures import windowed_entropy

    out: dict[str, Any] = {
        f"distinct_{t}s": len(set(actions[:t])) for t in CHECKPOINTS_S if t <= len(actions)
    }
    out["entropy_bits_per_window"] = windowed_entropy(actions, window)
    return out


def exploration(
    seeds: Sequence[int],
    duration_s: float = 180.0,
    presets: Sequence[str] = ("fast", "slow"),
    agent_params: Mapping[str, Any] | None = None,
) -> list[dict[str, Any]]:
    """Distinct actions and entropy over time: fast vs slow, unresponsive vs contingent partner.

    Runs the agent (seat 0) in ``ball_passing`` with seat 1 replaced by each of
    :data:`EXPLORATION_PARTNERS`; returns one row per (preset, partner) with
    means over seeds. ``agent_params`` are further keyword arguments of the
    agent (e.g. ``{"memory": "pooled"}``).
    """
    from cocreate_ma import scenario
    from cocreate_ma.players import registry as roster
    from cocreate_ma.record.measures import decisions
    from cocreate_ma.session import run_scenario

    spec = scenario.load("ball_passing")
    rows = []
    for preset in presets:
        for partner, override in EXPLORATION_PARTNERS.items():
            assert override is not None
            per_seed = []
            for seed in seeds:
                agent = roster.build("cocreation_agent", {**(agent_params or {}), "preset": preset})
                other = roster.build(override[0], dict(override[1]))
                trajectory = run_scenario(spec, seed, [agent, other], duration_s=duration_s)
                per_seed.append(exploration_stats(decisions(trajectory, 0)[1].tolist()))
            row: dict[str, Any] = {"preset": preset, "partner": partner, "n": len(per_seed)}
            for key in per_seed[0]:
                if key.startswith("distinct"):
                    values = [s[key] for s in per_seed]
                    row[key] = [min(values), sum(values) / len(values), max(values)]
            windows = zip(*(s["entropy_bits_per_window"] for s in per_seed), strict=False)
            row["entropy_bits_per_window"] = [sum(w) / len(w) for w in windows]
            rows.append(row)
    return rows

"""Co-creation, measured: the paper's conditions against their baselines.

Each *cell* is a scenario with who sits in its seats. The cells:

- ``fast``: ``paper_condition_2``, the paper's model with γ = 3 and a naive
  participant (a different participant per seed);
- ``slow``: ``paper_condition_3``, the same with γ = 1;
- ``no_habituation``: ``paper_condition_2`` with the agent that never habituates;
- ``random``: ``paper_condition_2`` with the random player in the agent's seat
  (the same participants with a player that only acts by chance);
- ``robot_robot``: two fast agents;
- ``robot_robot_excitement`` and ``fast_excitement``: the same with the named
  extension, excitement-regulated habituation (``excitement_samples = 8``),
  in every agent seat;
- ``random_random``: two random players in the robot_robot world;
- ``fast_beta01``, ``slow_beta01``, ``no_habituation_beta01`` and
  ``robot_robot_beta01``: the same cells with the trust exponent β = 0.1
  instead of 0.5 in every agent seat. The paper leaves β open (0 < β < 1);
  a smaller β flattens trust, so the agent follows the response
  predictability I of actions it has tried only a little.
- ``fast_pooled``, ``slow_pooled`` and ``robot_robot_pooled``: the same cells
  with the pooled memory in every agent seat (exact action match in the
  conditional, an action kernel of 0.1 on p(c, a) and I pooled over it) instead
  of the dense joint action kernel.
- ``fast_wide_action`` and ``slow_wide_action``: the paper's model with the
  joint memory's action kernel widened from 0.1 to 0.2 (the grid's spacing),
  so trust and the conditional reach the neighbouring grid actions.

By default the cells of the paper's model and its baselines run
(:data:`DEFAULT_CELLS`); the extension and ablation cells are named.

Every cell runs the same seeds. A session counts for a game when the game
was reciprocated (two cycles in a row); "any" when some game was. Beside
each count stands its chance baseline from the same sessions: the detectors
run on the time-shift surrogate (:mod:`cocreate_ma.games.chance`), which
keeps what each seat did and destroys only their coupling in time. Rates are
compared with one-sided Fisher exact tests.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from typing import Any

from cocreate_ma.studies.study import wilson
from cocreate_ma.studies.sweep import Job, SeatOverride, run_jobs

#: The named extension: excitement-regulated habituation (see AgentConfig).
EXCITED: SeatOverride = ("cocreation_agent", {"preset": "fast", "excitement_samples": 8.0})
#: The paper's model with a flatter trust (β = 0.1; the paper asks only 0 < β < 1).
LOW_BETA = {"beta": 0.1}
FAST_LOW_BETA: SeatOverride = ("cocreation_agent", {"preset": "fast", **LOW_BETA})
#: The pooled memory: exact-match conditional, action kernel on p(c, a), I pooled.
POOLED = {"memory": "pooled"}
#: The joint memory's action kernel at the grid's spacing (0.2) instead of 0.1.
WIDE_ACTION = {"action_bandwidth": 0.2}
Cells = dict[str, tuple[str, tuple[SeatOverride, SeatOverride]]]


def _presets(suffix: str, params: Mapping[str, Any]) -> Cells:
    """Cells ``fast_<suffix>`` and ``slow_<suffix>``: those cells' agent seat with ``params``."""
    return {
        f"{preset}_{suffix}": (scenario, (("cocreation_agent", {"preset": preset, **params}), None))
        for preset, scenario in (("fast", "paper_condition_2"), ("slow", "paper_condition_3"))
    }


#: Cell -> (scenario, seat overrides).
CELLS: Cells = {
    "fast": ("paper_condition_2", (None, None)),
    "slow": ("paper_condition_3", (None, None)),
    "no_habituation": ("paper_condition_2", (("no_habituation_agent", {}), None)),
    "random": ("paper_condition_2", (("random", {}), None)),
    "robot_robot": ("robot_robot", (None, None)),
    "robot_robot_excitement": ("robot_robot", (EXCITED, EXCITED)),
    "fast_excitement": ("paper_condition_2", (EXCITED, None)),
    "random_random": ("robot_robot", (("random", {}), ("random", {}))),
    **_presets("beta01", LOW_BETA),
    "no_habituation_beta01": ("paper_condition_2", (("no_habituation_agent", LOW_BETA), None)),
    "robot_robot_beta01": ("robot_robot", (FAST_LOW_BETA, FAST_LOW_BETA)),
    **_presets("pooled", POOLED),
    **_presets("wide_action", WIDE_ACTION),
    "robot_robot_pooled": (
        "robot_robot",
        (("cocreation_agent", {"preset": "fast", **POOLED}),) * 2,
    ),
}
#: The cells of the paper's model and its baselines (the others are ablations).
DEFAULT_CELLS = tuple(
    c for c in CELLS if not c.endswith(("_excitement", "_beta01", "_pooled", "_wide_action"))
)
GAMES = ("passing", "rolling", "drop_take", "feint", "complementary")


def jobs(
    seeds: Sequence[int], duration_s: float = 180.0, cells: Sequence[str] = DEFAULT_CELLS
) -> list[Job]:
    """One job per (cell, seed)."""
    unknown = sorted(set(cells) - set(CELLS))
    if unknown:
        raise ValueError(f"unknown cells {unknown}; choose from {sorted(CELLS)}")
    return [
        Job(CELLS[c][0], seed, label=c, duration_s=duration_s, seats=CELLS[c][1])
        for c in cells
        for seed in seeds
    ]


def fisher_greater(k1: int, n1: int, k2: int, n2: int) -> float:
    """One-sided Fisher exact p that rate 1 (k1 of n1) exceeds rate 2 (k2 of n2)."""
    from scipy.stats import fisher_exact

    if n1 == 0 or n2 == 0:
        return math.nan
    _, p = fisher_exact([[k1, n1 - k1], [k2, n2 - k2]], alternative="greater")
    return float(p)


def mcnemar_greater(observed: Sequence[bool], baseline: Sequence[bool]) -> float:
    """Exact one-sided McNemar p that ``observed`` is true more often than ``baseline``.

    For paired outcomes (a session and its own surrogate): a binomial test on
    the discordant pairs, under the null that either kind is equally likely.
    """
    from scipy.stats import binomtest

    b = sum(o and not s for o, s in zip(observed, baseline, strict=True))
    c = sum(s and not o for o, s in zip(observed, baseline, strict=True))
    if b + c == 0:
        return 1.0
    return float(binomtest(b, b + c, 0.5, alternative="greater").pvalue)


def _any(per_game: Mapping[str, Any]) -> bool:
    return any(bool(v["reciprocated"] if isinstance(v, Mapping) else v) for v in per_game.values())


def tabulate(results: Sequence[Mapping[str, Any]]) -> list[dict[str, Any]]:
    """One row per cell: counts with intervals, chance baselines, the funnel's ball time."""
    cells: dict[str, list[Mapping[str, Any]]] = {}
    for r in results:
        cells.setdefault(r["label"], []).append(r)
    rows = []
    for cell, group in cells.items():
        n = len(group)
        k_any = sum(_any(r["games"]) for r in group)
        # The baseline counts only sessions long enough to shift (paired with them).
        paired = [r for r in group if r["games_shifted"] is not None]
        obs_any = [_any(r["games"]) for r in paired]
        shift_any = [_any(r["games_shifted"]) for r in paired]
        row: dict[str, Any] = {
            "cell": cell,
            "n": n,
            "any": k_any,
            "any_ci95": list(wilson(k_any, n)),
            "n_shifted": len(paired),
            "any_shifted": sum(shift_any),
            "p_any_vs_shifted": mcnemar_greater(obs_any, shift_any) if paired else math.nan,
        }
        for g in GAMES:
            obs = [bool(r["games"][g]["reciprocated"]) for r in paired]
            shifted = [bool(r["games_shifted"][g]) for r in paired]
            row[g] = sum(bool(r["games"][g]["reciprocated"]) for r in group)
            row[f"{g}_shifted"] = sum(shifted)
            row[f"p_{g}_vs_shifted"] = mcnemar_greater(obs, shifted) if paired else math.nan
        oop = [r["diagnose"]["ball"]["out_of_play_fraction"] for r in group]
        row["out_of_play_mean"] = sum(oop) / n
        row["out_of_play_max"] = max(oop)
        up = [_second_more_ruled(r) for r in group]
        row["second_more_ruled"] = [
            sum(u for u in up if u is not None),
            sum(u is not None for u in up),
        ]
        rows.append(row)
    return rows


def _second_more_ruled(result: Mapping[str, Any]) -> bool | None:
    """In the session's first reciprocated game with agent values: was cycle 2 more ruled?"""
    for g in GAMES:
        cell = result["games"][g]
        diffs = cell.get("second_vs_first") if cell["reciprocated"] else None
        values = [v for k, v in (diffs or {}).items() if k.startswith("ruled") and v is not None]
        if values:
            total = sum(values)
            return None if total == 0 else bool(total > 0)  # a tie says neither
    return None


def comparisons(rows: Sequence[Mapping[str, Any]]) -> list[dict[str, Any]]:
    """The paper's contrasts as one-sided Fisher tests on "any reciprocated game"."""
    by = {r["cell"]: r for r in rows}
    pairs = [
        ("fast", "slow"),
        ("fast", "no_habituation"),
        ("fast", "random"),
        ("robot_robot", "random_random"),
        ("robot_robot_excitement", "robot_robot"),
        ("fast_excitement", "fast"),
        ("fast_beta01", "slow_beta01"),
        ("fast_beta01", "no_habituation_beta01"),
        ("fast_beta01", "random"),
        ("fast_beta01", "fast"),
        ("robot_robot_beta01", "random_random"),
        ("robot_robot_beta01", "robot_robot"),
        ("fast_pooled", "slow_pooled"),
        ("fast_pooled", "random"),
        ("fast_pooled", "fast"),
        ("fast", "fast_pooled"),
        ("robot_robot_pooled", "random_random"),
    ]
    out = []
    for a, b in pairs:
        if a in by and b in by:
            ra, rb = by[a], by[b]
            out.append(
                {
                    "higher": a,
                    "lower": b,
                    "rates": [ra["any"] / ra["n"], rb["any"] / rb["n"]],
                    "p": fisher_greater(ra["any"], ra["n"], rb["any"], rb["n"]),
                }
            )
    return out


def markdown(rows: Sequence[Mapping[str, Any]]) -> str:
    """The table: per cell, any game and each game, each with its time-shift baseline."""
    head = "| cell | n | any game (95% CI) | shifted (p) | " + " | ".join(GAMES)
    head += " | ball out of play (mean, max) | 2nd cycle more ruled |"
    lines = [head, "|" + "---|" * (6 + len(GAMES))]
    for r in rows:
        lo, hi = r["any_ci95"]
        games = " | ".join(f"{r[g]} ({r[f'{g}_shifted']})" for g in GAMES)
        k, m = r["second_more_ruled"]
        lines.append(
            f"| {r['cell']} | {r['n']} | {r['any']} ({lo:.2f}-{hi:.2f}) | "
            f"{_shift_cell(r)} | "
            f"{games} | {r['out_of_play_mean']:.1%}, {r['out_of_play_max']:.1%} | "
            f"{f'{k}/{m}' if m else '-'} |"
        )
    lines.append("")
    lines.append(
        "Game cells: reciprocated sessions (time-shift baseline in brackets; p: exact "
        "one-sided McNemar, session against its own surrogate). The surrogate keeps the "
        "ball on seat 0's clock, so for ball games it is near 0 by construction: judge "
        "those against the random cells. Contrasts: one-sided Fisher, uncorrected."
    )
    for c in comparisons(rows):
        lines.append(
            f"- {c['higher']} > {c['lower']}: {c['rates'][0]:.2f} vs {c['rates'][1]:.2f}, "
            f"one-sided Fisher p = {c['p']:.3g}"
        )
    return "\n".join(lines)


def _shift_cell(row: Mapping[str, Any]) -> str:
    if not row["n_shifted"]:
        return "-"
    return f"{row['any_shifted']}/{row['n_shifted']} (p={row['p_any_vs_shifted']:.2g})"


def run(
    seeds: Sequence[int],
    duration_s: float = 180.0,
    cells: Sequence[str] = DEFAULT_CELLS,
    *,
    workers: int | None = None,
    scheduler: str | None = None,
    on_result: Callable[[int, dict[str, Any]], None] | None = None,
) -> tuple[list[dict[str, Any]], list[dict[str, Any]]]:
    """Run the cells over the seeds; return (per-session results, table rows)."""
    cells = list(dict.fromkeys(cells))  # a cell named twice runs once
    results = run_jobs(
        jobs(seeds, duration_s, cells), workers=workers, scheduler=scheduler, on_result=on_result
    )
    return results, tabulate(results)

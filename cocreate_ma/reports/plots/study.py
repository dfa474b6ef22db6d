"""Figures over a study's sessions, from its ``results.jsonl`` alone.

:func:`emergence_figure`: per game (and any game), the fraction of each
condition's sessions in which it was reciprocated, with 95 % Wilson
intervals; a black tick gives the time-shift chance baseline of the same
sessions, and a hollow diamond a reference's fraction (the paper's) where
the study gives one for that cell.

:func:`entropy_figure`: the entropy (bits) of the agent's chosen actions in
consecutive windows of 30 decisions, mean and 95 % interval of the mean
over each condition's sessions: higher means more varied actions.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

import numpy as np
from matplotlib.figure import Figure

from cocreate_ma.record.measures import ENTROPY_WINDOW
from cocreate_ma.studies.result import SessionResult
from cocreate_ma.studies.stats import wilson
from cocreate_ma.studies.table import games_of


def _groups(results: Sequence[SessionResult]) -> dict[str, list[SessionResult]]:
    by: dict[str, list[SessionResult]] = {}
    for r in results:
        by.setdefault(r.label, []).append(r)
    return by


def emergence_figure(
    results: Sequence[SessionResult],
    references: Mapping[str, Mapping[str, int]] | None = None,
    title: str = "",
) -> Figure:
    """Reciprocation rate per game (every detector of the sessions) and cell.

    Args:
        results: The sessions.
        references: Cell -> counts from elsewhere (``n`` and per game), drawn
            as hollow diamonds.
        title: The figure's title.
    """
    by = _groups(results)
    games = [*games_of(results), "any"]
    paper = references
    width = 0.8 / max(1, len(by))
    fig = Figure(figsize=(11, 4.8), layout="constrained")
    ax = fig.subplots()
    for c, (label, group) in enumerate(by.items()):
        n = len(group)
        x = np.arange(len(games)) + (c - (len(by) - 1) / 2) * width
        ks, lows, highs, base = [], [], [], []
        for g in games:
            k = sum(r.reciprocated(g) for r in group)
            lo, hi = wilson(k, n)
            ks.append(k / n)
            # At k = n (or 0) the interval's end is the rate within rounding: never below it.
            lows.append(max(0.0, k / n - lo))
            highs.append(max(0.0, hi - k / n))
            shifted = [r.shifted(g) for r in group if r.games_shifted is not None]
            base.append(sum(map(bool, shifted)) / len(shifted) if shifted else math.nan)
        ax.bar(x, ks, width * 0.9, color=f"C{c}", label=f"{label} (n = {n})")
        ax.errorbar(x, ks, yerr=[lows, highs], fmt="none", ecolor="k", lw=0.8, capsize=2)
        ax.plot(x, base, "_", color="k", ms=10, mew=2)
        if paper and label in paper:
            rates = [paper[label].get(g, 0) / paper[label]["n"] for g in games]
            ax.plot(x, rates, "D", mfc="none", mec="k", ms=6)
    ax.plot([], [], "_", color="k", ms=10, mew=2, label="time-shift chance baseline")
    if paper:
        ax.plot([], [], "D", mfc="none", mec="k", label="reference (e.g. the paper)")
    ax.set_xticks(range(len(games)), games)
    ax.set_ylim(0, 1.05)
    ax.set_ylabel("fraction of sessions reciprocated\n(2+ cycles in a row; bars: 95% CI)")
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))  # clear of the data
    fig.suptitle(title or "Emergence: reciprocated games per condition", fontsize=10)
    return fig


def entropy_figure(
    results: Sequence[SessionResult],
    labels: Sequence[str] | None = None,
    title: str = "",
) -> Figure:
    """Windowed action entropy over time, per condition (default: every condition)."""
    by = _groups(results)
    fig = Figure(figsize=(8, 4.2), layout="constrained")
    ax = fig.subplots()
    for c, (label, group) in enumerate(by.items()):
        if labels is not None and label not in labels:
            continue
        windows = [(r.actions[0].get("entropy_bits_per_window") or []) if r.actions else []
                   for r in group]  # fmt: skip
        length = max((len(w) for w in windows), default=0)
        if not length:
            continue
        mean, half = [], []
        for i in range(length):
            v = np.array([w[i] for w in windows if len(w) > i])
            mean.append(v.mean())
            half.append(1.96 * v.std(ddof=1) / math.sqrt(v.size) if v.size > 1 else 0.0)
        t = (np.arange(length) + 0.5) * ENTROPY_WINDOW
        m, h = np.array(mean), np.array(half)
        ax.plot(t, m, "o-", color=f"C{c}", label=f"{label} (n = {len(group)})")
        ax.fill_between(t, m - h, m + h, color=f"C{c}", alpha=0.2)
    ax.axhline(math.log2(ENTROPY_WINDOW), color="k", lw=0.5, ls=":")
    ax.text(0, math.log2(ENTROPY_WINDOW), " all different", fontsize=7, va="bottom")
    ax.set_xlabel(f"decision (one a second; windows of {ENTROPY_WINDOW})")
    ax.set_ylabel("action entropy per window (bits)\n(mean, 95% CI of the mean)")
    if ax.get_legend_handles_labels()[0]:
        ax.legend(fontsize=7)
    else:
        ax.text(0.5, 0.5, f"no session reached {ENTROPY_WINDOW} decisions", ha="center",
                transform=ax.transAxes)  # fmt: skip
    fig.suptitle(title or "Action entropy over time", fontsize=10)
    return fig

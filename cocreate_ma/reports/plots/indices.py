"""The agent's indices over time (the paper's Fig. 14, and what drives its choice).

:func:`figure`: ruled at the chosen action (top) and the prediction error of
each observed response (bottom, surprise minus the predicted entropy, nats;
below 0: the response was better predicted than expected), one line per rule
type. Each game's cycles are shaded and numbered, and a short bar over each
cycle shows that cycle's mean (the values the catalogue compares: the
paper's finding is that the second cycle is more ruled, with a smaller error).

:func:`values_figure`: motiv, habit and trust per rule type at the chosen
action over time; with snapshots, a dashed line gives the median over all
125 actions at each decision.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from matplotlib.figure import Figure
from matplotlib.ticker import NullLocator

from cocreate_ma.reports.plots import GAME_COLOURS, rule_names, title

_RULE_STYLES = ("-", "--", "-.", ":")


def figure(trajectory: Any, catalogue: Any, seat: int) -> Figure:
    """Ruled and prediction error of ``seat``'s agent, with the games' cycles."""
    t = trajectory.column("t_s")
    decided = trajectory.column(f"seat{seat}_decided") > 0.5
    rules = rule_names(trajectory, seat)
    fig = Figure(figsize=(12, 6), layout="constrained")
    top, bottom = fig.subplots(2, 1, sharex=True)
    for k, rule in enumerate(rules):
        colour = f"C{k}"
        top.plot(
            t[decided],
            trajectory.column(f"seat{seat}_ruled_{rule}")[decided],
            ".-", color=colour, lw=0.8, ms=3, label=f"ruled, {rule} rule",
        )  # fmt: skip
        bottom.plot(
            t, trajectory.column(f"seat{seat}_pred_error_{rule}"),
            color=colour, lw=0.8, drawstyle="steps-post", label=f"prediction error, {rule} rule",
        )  # fmt: skip
    _cycles(top, bottom, catalogue, seat, rules)
    bottom.axhline(0.0, color="k", lw=0.5, ls=":")
    top.set_ylabel("ruled(c, a) at the chosen action")
    bottom.set_ylabel("prediction error (nats)")
    bottom.set_xlabel("time (s)")
    bottom.set_xlim(t[0], t[-1])
    top.legend(loc="upper left", fontsize=7)
    bottom.legend(loc="upper left", fontsize=7)
    fig.suptitle(
        f"Response-predictability and prediction error, seat {seat} - {title(trajectory)}\n"
        "shaded: each detected game's cycles (numbered); bars: the cycle's mean per rule type",
        fontsize=10,
    )
    return fig


def _cycles(top: Any, bottom: Any, catalogue: Any, seat: int, rules: list[str]) -> None:
    key = f"seat_{seat}"
    for d in catalogue.detections:
        colour = GAME_COLOURS.get(d.game, "tab:gray")
        for n, cycle in enumerate(d.cycles, start=1):
            alpha = 0.25 if n % 2 else 0.12
            for ax in (top, bottom):
                ax.axvspan(cycle.start_s, cycle.end_s, color=colour, alpha=alpha, lw=0)
            top.text(
                (cycle.start_s + cycle.end_s) / 2, 1.01, f"{d.game} {n}" if n == 1 else str(n),
                transform=top.get_xaxis_transform(), ha="center", va="bottom", fontsize=6,
                color=colour, clip_on=False,
            )  # fmt: skip
            means = cycle.agent.get(key, {})
            for k, rule in enumerate(rules):
                for ax, name in ((top, f"ruled_{rule}"), (bottom, f"pred_error_{rule}")):
                    if name in means:
                        ax.hlines(
                            means[name], cycle.start_s, cycle.end_s, color=f"C{k}", lw=2.5,
                            alpha=0.9,
                        )  # fmt: skip


def values_figure(trajectory: Any, seat: int, snapshots: Any | None = None) -> Figure:
    """Motiv, habit and trust per rule type of ``seat``'s agent over its decisions."""
    t = trajectory.column("t_s")
    decided = trajectory.column(f"seat{seat}_decided") > 0.5
    rules = rule_names(trajectory, seat)
    fig = Figure(figsize=(12, 7), layout="constrained")
    axes = fig.subplots(3, 1, sharex=True)
    frame = None
    if snapshots is not None:
        frame = snapshots.to_pandas()
        frame = frame[frame["seat"] == seat]
    for ax, key in zip(axes, ("motiv", "habit", "trust"), strict=True):
        for k, rule in enumerate(rules):
            colour = f"C{k}"
            if frame is not None and f"{key}_{rule}" in frame:
                chosen = frame[frame["chosen"]].sort_values("decision")
                ax.plot(chosen["t_s"], chosen[f"{key}_{rule}"], ".-", color=colour, lw=0.8,
                        ms=3, label=f"{rule} rule, chosen action")  # fmt: skip
                median = frame.groupby("decision")[[f"{key}_{rule}", "t_s"]].median()
                ax.plot(median["t_s"], median[f"{key}_{rule}"], "--", color=colour, lw=0.8,
                        label=f"{rule} rule, median of the 125 actions")  # fmt: skip
            elif f"seat{seat}_{key}_{rule}" in trajectory.table.column_names:
                values = trajectory.column(f"seat{seat}_{key}_{rule}")[decided]
                ax.plot(t[decided], values, ".-", color=colour, lw=0.8, ms=3,
                        label=f"{rule} rule, chosen action")  # fmt: skip
        if key == "motiv" and frame is None:
            values = trajectory.column(f"seat{seat}_motiv")[decided]
            ax.plot(t[decided], values, ".-", color="k", lw=0.8, ms=3, label="sum over rule types")
        ax.set_ylabel(key)
        if key != "habit" and np.any(ax.get_ylim()[1] > 0):
            ax.set_yscale("symlog", linthresh=1e-3)
            ax.yaxis.set_minor_locator(NullLocator())
        ax.legend(loc="upper left", fontsize=7, ncols=2)
    axes[-1].set_xlabel("time (s)")
    axes[-1].set_xlim(t[0], t[-1])
    fig.suptitle(
        f"motiv = ruled x exp(-habit), habit and trust = p(c, a)^beta, seat {seat} - "
        f"{title(trajectory)}",
        fontsize=10,
    )
    return fig

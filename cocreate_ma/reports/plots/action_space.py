"""All 125 actions in ruled-habit space at given times (the paper's Fig. 15-17).

One column per time, one row per rule type. Each point is one action of
the agent's grid at its latest decision at or before that time: ruled(c, a)
(response-predictability) across, habit(c, a) (response-habituation) up.
Colour counts how often the agent had chosen the action by then (grey: never),
and a star marks the action it chose at that decision. Ruled spans many
orders of magnitude, so its axis is logarithmic, and values below
:data:`RULED_FLOOR` are drawn at the floor.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from matplotlib.colors import Normalize
from matplotlib.figure import Figure
from matplotlib.ticker import LogLocator, NullLocator

from cocreate_ma.record import decisions
from cocreate_ma.reports.plots import title

RULED_FLOOR = 1e-6


def figure(snapshots: Any, trajectory: Any, seat: int, at_s: Sequence[float]) -> Figure:
    """The action-space figure of ``seat`` at each time of ``at_s``.

    Raises:
        ValueError: The seat took no decision by one of the times.
    """
    rules = decisions.rule_names(snapshots)
    frames = [decisions.at(snapshots, seat, t).to_pandas() for t in at_s]
    history = _history(snapshots, seat)
    top = max(1, max(int((history[:, 0] <= t + 1e-9).sum()) for t in at_s))
    norm = Normalize(0, max(2, int(np.bincount(history[:, 1].astype(int)).max())))
    fig = Figure(figsize=(4 * len(at_s) + 1, 3.6 * len(rules)), layout="constrained")
    axes = np.atleast_2d(fig.subplots(len(rules), len(at_s), sharex="row", sharey="row"))
    if len(at_s) == 1:
        axes = axes.reshape(len(rules), 1)
    scatter = None
    for col, (t, frame) in enumerate(zip(at_s, frames, strict=True)):
        decided_s = float(frame["t_s"].iloc[0])
        upto = history[history[:, 0] <= decided_s + 1e-9, 1].astype(int)
        counts = np.bincount(upto, minlength=len(frame))[frame["action"].to_numpy()]
        for row, rule in enumerate(rules):
            ax = axes[row, col]
            x = np.maximum(frame[f"ruled_{rule}"].to_numpy(), RULED_FLOOR)
            y = frame[f"habit_{rule}"].to_numpy()
            never = counts == 0
            ax.scatter(x[never], y[never], s=12, facecolors="none", edgecolors="0.6", lw=0.6)
            scatter = ax.scatter(
                x[~never], y[~never], c=counts[~never], cmap="viridis", norm=norm, s=22
            )
            chosen = frame["chosen"].to_numpy()
            ax.scatter(x[chosen], y[chosen], marker="*", s=160, color="red", edgecolors="k")
            ax.set_xscale("log")
            # Minor log ticks are many text objects and cost most of the drawing time.
            ax.xaxis.set_minor_locator(NullLocator())
            ax.xaxis.set_major_locator(LogLocator(numticks=5))
            ax.grid(alpha=0.3)
            if row == 0:
                ax.set_title(f"at {t:g} s (decision at {decided_s:g} s)", fontsize=9)
            if col == 0:
                ax.set_ylabel(f"{rule} rule\nhabit(c, a)")
            if row == len(rules) - 1:
                ax.set_xlabel("ruled(c, a) (log; floor 1e-6)")
    assert scatter is not None
    bar = fig.colorbar(scatter, ax=axes, shrink=0.8)
    bar.set_label(f"times chosen so far (of up to {top} decisions; hollow grey: never)")
    fig.suptitle(
        f"All 125 actions, response-predictability vs response-habituation, seat {seat}"
        f" - {title(trajectory)}\nred star: the action chosen at that decision",
        fontsize=10,
    )
    return fig


def _history(snapshots: Any, seat: int) -> np.ndarray:
    """(t_s, chosen action) of every decision of ``seat``, in time order."""
    seats = snapshots.column("seat").to_numpy()
    chosen = snapshots.column("chosen").to_numpy(zero_copy_only=False)
    keep = (seats == seat) & chosen
    t = snapshots.column("t_s").to_numpy()[keep]
    a = snapshots.column("action").to_numpy()[keep]
    order = np.argsort(t, kind="stable")
    return np.column_stack([t[order], a[order]])

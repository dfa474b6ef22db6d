"""The interaction over time (the paper's Fig. 13), from a trajectory and its catalogue.

Five panels share the time axis: each seat's reach, height and grasp (seat 0
is the robot's side, seat 1 the partner's; grasp above 0.5 closes the
hand), where the ball is and who holds it, and the events, one row per kind.
Every detected game is shaded across all panels and named in the top one;
a reciprocated game (two or more cycles) is shaded darker, and thin lines
separate its cycles.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from matplotlib.figure import Figure

from cocreate_ma.reports.plots import BALL_COLOUR, GAME_COLOURS, SEAT_COLOURS, title

#: Event kinds drawn in the event panel, top to bottom (others are left out).
EVENT_ROWS = (
    "grasp",
    "release",
    "cross",
    "land",
    "roll_start",
    "extend_start",
    "retract_start",
)


def shade_games(axes: Any, catalogue: Any, label_axis: Any | None = None) -> None:
    """Shade each detection on every axis; name it on ``label_axis``."""
    for d in catalogue.detections:
        colour = GAME_COLOURS.get(d.game, "tab:gray")
        alpha = 0.22 if d.reciprocated else 0.08
        for ax in axes:
            ax.axvspan(d.start_s, d.end_s, color=colour, alpha=alpha, lw=0)
            for cycle in d.cycles[1:]:
                ax.axvline(cycle.start_s, color=colour, lw=0.6, alpha=0.8)
        if label_axis is not None:
            text = f"{d.game} x{d.n_cycles}"
            label_axis.text(
                d.start_s, 1.02, text, color=colour, fontsize=7, va="bottom",
                transform=label_axis.get_xaxis_transform(), clip_on=False,
            )  # fmt: skip


def figure(trajectory: Any, catalogue: Any) -> Figure:
    """The timeline figure of one session."""
    t = trajectory.column("t_s")
    fig = Figure(figsize=(12, 8.5), layout="constrained")
    axes = fig.subplots(5, 1, sharex=True, height_ratios=[1, 1, 1, 1.1, 1.1])
    for ax, part in zip(axes[:3], ("reach", "height", "grasp"), strict=False):
        for seat in (0, 1):
            ax.plot(t, trajectory.column(f"seat{seat}_{part}"), color=SEAT_COLOURS[seat], lw=1)
        ax.set_ylim(-0.05, 1.05)
        ax.set_ylabel(part)
    axes[2].axhline(0.5, color="k", lw=0.5, ls=":")
    axes[0].plot([], [], color=SEAT_COLOURS[0], label="seat 0 (robot side)")
    axes[0].plot([], [], color=SEAT_COLOURS[1], label="seat 1 (partner side)")
    axes[0].legend(loc="upper right", fontsize=7, ncols=2)
    _ball(axes[3], trajectory, t)
    _events(axes[4], trajectory)
    shade_games(axes, catalogue, axes[0])
    axes[-1].set_xlabel("time (s)")
    axes[-1].set_xlim(t[0], t[-1])
    fig.suptitle(
        f"Interaction timeline - {title(trajectory)}\n"
        "shaded: detected games (darker: reciprocated, lines between cycles)",
        fontsize=10,
    )
    return fig


def _ball(ax: Any, trajectory: Any, t: np.ndarray) -> None:
    x = trajectory.column("ball_x_m")
    holder = trajectory.column("holder")
    ax.plot(t, x, color=BALL_COLOUR, lw=1, label="ball x (m)")
    for seat in (0, 1):
        held = np.where(holder == seat, x, np.nan)
        ax.plot(t, held, color=SEAT_COLOURS[seat], lw=3, alpha=0.7, label=f"held by seat {seat}")
    floor = trajectory.column("ball_on_floor").astype(bool)
    ax.plot(t[floor], x[floor], ",", color="k", label="on the floor")
    ax.axhline(0.0, color="k", lw=0.5, ls=":")
    ax.set_ylabel("ball x (m)\n(0: the middle)")
    ax.legend(loc="upper right", fontsize=7, ncols=4)


def _events(ax: Any, trajectory: Any) -> None:
    by_kind: dict[str, list[tuple[float, int]]] = {k: [] for k in EVENT_ROWS}
    for e in trajectory.events:
        if e.kind in by_kind:
            by_kind[e.kind].append((e.t_s, e.seat))
    for row, kind in enumerate(EVENT_ROWS):
        for seat in (0, 1, -1):
            times = [ts for ts, s in by_kind[kind] if s == seat]
            colour = SEAT_COLOURS[seat] if seat in (0, 1) else BALL_COLOUR
            ax.plot(times, [row] * len(times), "|", color=colour, ms=8, mew=1.5)
    ax.set_yticks(range(len(EVENT_ROWS)), EVENT_ROWS, fontsize=7)
    ax.set_ylim(len(EVENT_ROWS) - 0.5, -0.5)
    ax.set_ylabel("events\n(colour: seat)")

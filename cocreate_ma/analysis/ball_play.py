"""The ball in play: free and dead stretches, where the dead ball lay, possession.

A *free stretch* is a maximal run of control steps in which
nobody holds the ball (step ``i`` covers ``(t[i-1], t[i]]`` and is free when
``holder[i] == -1``). Its first ``dead_after_s`` are in play; the rest is
*out of play*, whether the ball rests or rolls. A *dead stretch* is a free
stretch longer than ``dead_after_s`` (its length counts whole). Where the
ball lay while out of play is given as time-weighted quantiles and a
histogram of its x, the share of that time it was within reach of each hand
(its centre within grasping distance of the rectangle a hand's centre can
reach), and the share it was at rest (slower than 0.05 m/s, the event
detector's ``ball_off_m_s``). *Possession*, per seat: the time it held the
ball, and the share of that time the ball was within reach of the other
hand (so that the other could take it); ``kept_most`` is 1 when the seat
held the ball for more than half of the session. Where the hands reach
follows from the record's world config (:func:`recorded_world`,
:func:`reachable`).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from cocreate_ma.record.trajectory import Trajectory

#: Seconds of a free stretch that are still in play, unless told otherwise.
DEAD_AFTER_S = 5.0
#: Bin edges (m) of the out-of-play ball-x histogram.
X_EDGES_M = tuple(round(-1.0 + 0.1 * i, 1) for i in range(21))
QUANTILES = (0.1, 0.25, 0.5, 0.75, 0.9)


def free_stretches(t_s: np.ndarray, holder: np.ndarray) -> list[tuple[float, float]]:
    """(start, end) times of each maximal run of steps in which nobody holds the ball."""
    free = np.asarray(holder)[1:] < 0
    edges = np.diff(np.r_[0, free.astype(int), 0])
    starts, ends = np.flatnonzero(edges == 1), np.flatnonzero(edges == -1)
    return [(float(t_s[a]), float(t_s[b])) for a, b in zip(starts, ends, strict=True)]


def out_of_play_weights(t_s: np.ndarray, holder: np.ndarray, dead_after_s: float) -> np.ndarray:
    """Per row, the seconds of its step that are out of play (row 0: none)."""
    t = np.asarray(t_s, float)
    w = np.zeros(len(t))
    for start, end in free_stretches(t, holder):
        dead = start + dead_after_s
        rows = slice(int(np.searchsorted(t, start)) + 1, int(np.searchsorted(t, end)) + 1)
        w[rows] = np.clip(
            np.minimum(t[rows], end) - np.maximum(t[rows.start - 1 : rows.stop - 1], dead), 0, None
        )
    return w


def recorded_world(trajectory: Trajectory) -> dict[str, float]:
    """The recorded world config (defaults where the sidecar has none)."""
    from cocreate_ma.world.config import WorldConfig

    recorded = (trajectory.meta.get("env") or {}).get("world")
    if not recorded:
        return dataclasses.asdict(WorldConfig())
    # Records from before the valley floor have no slope: theirs was flat.
    return {**dataclasses.asdict(WorldConfig()), "floor_slope_deg": 0.0, **recorded}


def reachable(x: np.ndarray, z: np.ndarray, seat: int, world: Mapping[str, float]) -> np.ndarray:
    """Whether a ball at (x, z) is within grasping distance of ``seat``'s hand range.

    Heights count from the floor beneath the point (a valley floor of
    ``floor_slope_deg``, if the world has one). A ball on the floor counts
    with the world's ``floor_touch_margin_m`` where it has one.
    """
    d, r0, r1 = world["seat_distance_m"], world["reach_min_m"], world["reach_max_m"]
    lo, hi = (-d + r0, -d + r1) if seat == 0 else (d - r1, d - r0)
    z = z - np.abs(x) * math.tan(math.radians(world["floor_slope_deg"]))  # above the floor
    z_lo, z_hi = world["ball_radius_m"], world["height_max_m"]
    dx = np.maximum(np.maximum(lo - x, x - hi), 0)
    dz = np.maximum(np.maximum(z_lo - z, z - z_hi), 0)
    grasp: Any = world["hand_radius_m"] + world["ball_radius_m"] + world["touch_margin_m"]
    lying_margin = world.get("floor_touch_margin_m")
    if lying_margin is not None:  # a lying ball is taken from further (a speed test aside)
        lying = z <= z_lo + 0.002
        grasp = np.where(lying, grasp - world["touch_margin_m"] + lying_margin, grasp)
    return np.asarray(np.hypot(dx, dz) <= grasp)


def weighted_quantiles(x: np.ndarray, w: np.ndarray) -> dict[str, float | None]:
    """The :data:`QUANTILES` of ``x`` weighted by ``w`` (None each without weight)."""
    keep = w > 0
    if not keep.any():
        return {f"q{round(q * 100)}": None for q in QUANTILES}
    order = np.argsort(x[keep])
    xs, cum = x[keep][order], np.cumsum(w[keep][order])
    return {
        f"q{round(q * 100)}": float(xs[min(int(np.searchsorted(cum, q * cum[-1])), len(xs) - 1)])
        for q in QUANTILES
    }


def ball_play(trajectory: Trajectory, dead_after_s: float = DEAD_AFTER_S) -> dict[str, Any]:
    """Ball-in-play time, dead stretches, where the dead ball lay, and possession.

    Args:
        trajectory: The recorded session.
        dead_after_s: Seconds of a free stretch that are still in play.
    """
    t, holder = trajectory.column("t_s"), trajectory.column("holder")
    session = float(t[-1] - t[0]) if len(t) else 0.0
    stretches = free_stretches(t, holder)
    lengths = [b - a for a, b in stretches]
    w = out_of_play_weights(t, holder, dead_after_s)
    out_s = float(sum(max(0.0, n - dead_after_s) for n in lengths))
    x, z = trajectory.column("ball_x_m"), trajectory.column("ball_z_m")
    speed = np.hypot(trajectory.column("ball_vx_m_s"), trajectory.column("ball_vz_m_s"))
    world = recorded_world(trajectory)
    near = [reachable(x, z, s, world) for s in (0, 1)]
    total = float(w.sum())

    def share(mask: np.ndarray) -> float | None:
        return float(w[mask].sum() / total) if total > 0 else None

    hist, _ = np.histogram(np.clip(x, X_EDGES_M[0], X_EDGES_M[-1] - 1e-9), X_EDGES_M, weights=w)
    return {
        "session_s": session,
        "out_of_play_s": out_s,
        "out_of_play_fraction": out_s / session if session > 0 else 0.0,
        "free_stretches": len(stretches),
        "dead_stretches": sum(n > dead_after_s for n in lengths),
        "longest_free_s": max(lengths, default=0.0),
        "longest_dead_s": max((n for n in lengths if n > dead_after_s), default=0.0),
        "dead_x_m": weighted_quantiles(x, w),
        "dead_x_hist_s": [float(v) for v in hist],
        "dead_reachable": {
            "seat_0": share(near[0]),
            "seat_1": share(near[1]),
            "either": share(near[0] | near[1]),
        },
        "dead_at_rest": share(speed < 0.05),
        "possession": _possession(t, holder, near, session),
    }


def _possession(
    t: np.ndarray, holder: np.ndarray, near: Sequence[np.ndarray], session_s: float
) -> dict[str, dict[str, float | None]]:
    """Per seat, how long it held the ball and how much of that within the other's reach."""
    dt = np.diff(np.asarray(t, float), prepend=t[0]) if len(t) else np.zeros(0)
    out: dict[str, dict[str, float | None]] = {}
    for s in (0, 1):
        held = np.asarray(holder) == s
        held_s = float(dt[held].sum())
        within = float(dt[held & near[1 - s]].sum())
        out[f"seat_{s}"] = {
            "held_s": held_s,
            "held_fraction": held_s / session_s if session_s > 0 else 0.0,
            "held_within_other_reach": within / held_s if held_s > 0 else None,
            "kept_most": float(session_s > 0 and held_s > 0.5 * session_s),
        }
    return out

"""What a seat's choices measure: its decisions in a record, and their entropy.

One definition each, used by the agent (:meth:`CoCreationAgent.action_entropy
<cocreate_ma.agent.CoCreationAgent.action_entropy>`), the sweep's per-session
summary, the exploration study and the co-creation funnel.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any, Literal

import numpy as np

#: Decisions per window of :func:`windowed_entropy` in the studies (one a second: 30 s).
ENTROPY_WINDOW = 30


def action_entropy(
    actions: Sequence[int] | np.ndarray, unit: Literal["bits", "nats"] = "bits"
) -> float:
    """The entropy of the empirical distribution of ``actions`` (0 for no actions).

    Args:
        actions: Action indices (any hashable integers).
        unit: ``"bits"`` (log base 2) or ``"nats"`` (natural log).
    """
    if len(actions) == 0:
        return 0.0
    _, counts = np.unique(np.asarray(actions), return_counts=True)
    p = counts / counts.sum()
    log = np.log2 if unit == "bits" else np.log
    return float(-(p * log(p)).sum())


def windowed_entropy(
    actions: Sequence[int] | np.ndarray, window: int = ENTROPY_WINDOW
) -> list[float]:
    """The entropy (bits) of each run of ``window`` consecutive actions (a partial run: none)."""
    return [
        action_entropy(actions[i : i + window]) for i in range(0, len(actions) - window + 1, window)
    ]


def decisions(trajectory: Any, seat: int) -> tuple[np.ndarray, np.ndarray]:
    """Rows and action indices of a seat's decisions (empty without ``action_index``).

    A seat's decisions are the rows its ``decided`` column marks; a player
    that records no ``decided`` column (the random player) decides once per
    change of its ``action_index``. Rows without an index are left out.
    """
    names = trajectory.table.column_names
    if f"seat{seat}_action_index" not in names:
        return np.zeros(0, int), np.zeros(0, int)
    index = trajectory.column(f"seat{seat}_action_index")
    if f"seat{seat}_decided" in names:
        rows = np.flatnonzero(trajectory.column(f"seat{seat}_decided") > 0.5)
    else:
        valid = np.flatnonzero(~np.isnan(index))
        rows = valid[np.r_[True, index[valid][1:] != index[valid][:-1]]] if valid.size else valid
    rows = rows[~np.isnan(index[rows])]
    return rows, index[rows].astype(int)

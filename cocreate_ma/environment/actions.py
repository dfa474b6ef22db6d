"""A seat's action -> the target posture it sets (checked, clipped): the env's every step."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

__all__ = ["target_of"]


def target_of(agent: str, value: Any) -> list[float]:
    """The target posture action ``value`` of ``agent`` sets, clipped to [0, 1].

    Raises:
        ValueError: Not numeric, a shape other than (3,), or a NaN or
            infinite value (naming agent and value).
    """
    if type(value) is np.ndarray and value.shape == (3,) and value.dtype.kind == "f":
        # The usual action, checked without converting it to another array first.
        a, b, c = value.tolist()
        total = a + b + c  # finite only if each is (or it overflows: the slow path)
        if total - total == 0.0:
            return [_unit(a), _unit(b), _unit(c)]
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"action for {agent} is not numeric: {value!r}") from exc
    if arr.shape != (3,):  # also catches scalars and nested sequences
        raise ValueError(
            f"action for {agent} must have shape (3,) (reach, height, grasp), "
            f"got shape {arr.shape}: {value!r}"
        )
    values = arr.tolist()
    if not all(math.isfinite(v) for v in values):
        raise ValueError(f"action for {agent} must be finite, got {value!r}")
    return [_unit(v) for v in values]


def _unit(v: float) -> float:
    """``min(max(v, 0.0), 1.0)`` to the bit (``-0.0`` stays), in fewer calls."""
    return v if 0.0 <= v <= 1.0 else (0.0 if v < 0.0 else 1.0)

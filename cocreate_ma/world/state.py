"""A snapshot of the world's physical state (pure data, no pybullet)."""

from __future__ import annotations

from dataclasses import dataclass, fields
from typing import Any

import numpy as np


@dataclass(frozen=True, eq=False)
class WorldState:
    """A snapshot of the world after a control step, in world units.

    Attributes:
        t_s: Simulated time.
        hand_pos_m: Hand centres, shape (2, 2): row = seat, columns (x, z).
        hand_vel_m_s: Hand velocities, shape (2, 2).
        posture: Ego-centric postures (reach, height, grasp), shape (2, 3).
        posture_vel: Ego-centric reach and height rates, shape (2, 2).
        ball_pos_m: Ball centre (x, z).
        ball_vel_m_s: Ball velocity (x, z).
        ball_spin_rad_s: Ball angular velocity about y.
        holder: Seat holding the ball, or -1.
        ball_on_floor: The ball touches the floor (within 2 mm).
    """

    t_s: float
    hand_pos_m: np.ndarray
    hand_vel_m_s: np.ndarray
    posture: np.ndarray
    posture_vel: np.ndarray
    ball_pos_m: np.ndarray
    ball_vel_m_s: np.ndarray
    ball_spin_rad_s: float
    holder: int
    ball_on_floor: bool

    def __eq__(self, other: object) -> bool:
        """Field-wise equality (arrays compared element-wise, exactly)."""
        if not isinstance(other, WorldState):
            return NotImplemented
        return all(
            np.array_equal(getattr(self, f.name), getattr(other, f.name)) for f in fields(self)
        )

    __hash__ = None  # type: ignore[assignment]  # mutable arrays inside

    def as_dict(self) -> dict[str, Any]:
        """Return plain Python numbers and lists (for infos and records)."""
        return {
            "t_s": self.t_s,
            "hand_pos_m": self.hand_pos_m.tolist(),
            "hand_vel_m_s": self.hand_vel_m_s.tolist(),
            "posture": self.posture.tolist(),
            "posture_vel": self.posture_vel.tolist(),
            "ball_pos_m": self.ball_pos_m.tolist(),
            "ball_vel_m_s": self.ball_vel_m_s.tolist(),
            "ball_spin_rad_s": self.ball_spin_rad_s,
            "holder": self.holder,
            "ball_on_floor": self.ball_on_floor,
        }


_new = object.__new__


def snapshot(**fields: Any) -> WorldState:
    """The :class:`WorldState` of these fields (all of them, by name), as ``WorldState(**fields)``.

    For the world's every control step: a frozen dataclass sets each field
    through ``object.__setattr__``, which costs more than the rest of the
    snapshot; the fields go straight into the instance's dictionary instead.
    """
    state: WorldState = _new(WorldState)
    state.__dict__.update(fields)
    return state

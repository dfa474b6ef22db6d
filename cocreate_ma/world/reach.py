"""Two pure geometric rules of the hands and the ball (no pybullet).

:class:`~cocreate_ma.world.physics.World` moves the hands kinematically and
checks the grasp at the control rate; these rules keep both honest between
two control steps.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

__all__ = ["closest_approach", "stop_at_a_pinched_ball"]


def closest_approach(start: Sequence[float], end: Sequence[float]) -> float:
    """Least length of a vector that moves in a straight line from ``start`` to ``end``.

    With a hand's position relative to the ball at the two ends of a control
    step, it is their least distance over the step, as if both moved in
    straight lines (over one step gravity bends the ball's path by less than
    a millimetre).
    """
    r0x, r0z = start
    dx, dz = end[0] - r0x, end[1] - r0z
    dd = dx * dx + dz * dz
    t = 1.0 if dd == 0.0 else min(max(-(r0x * dx + r0z * dz) / dd, 0.0), 1.0)
    return math.hypot(r0x + t * dx, r0z + t * dz)


def stop_at_a_pinched_ball(
    hands: Sequence[Sequence[float]],
    ball: Sequence[float],
    vels: list[list[float]],
    touch_m: float,
    dt_s: float,
) -> None:
    """Slow two hands that would both reach the ball this step so that they end touching it.

    A kinematic hand is not stopped by what it meets: two of them would crush
    the ball between them and squeeze it out, or pass through it. So when
    both hands (at ``hands``, moving at ``vels``, each an (x, z) pair) come
    within ``touch_m`` of the ball's centre within ``dt_s``, each hand's
    velocity is scaled down (its direction kept) so that it moves only as
    far as touching the ball, which stays held between them as by two hands
    pressing it. ``vels`` is changed in place; otherwise it is left alone.
    """
    scale = []
    for (hx, hz), (vx, vz) in zip(hands, vels, strict=True):
        nx, nz = ball[0] - hx, ball[1] - hz
        dist = math.hypot(nx, nz)
        into = (vx * nx + vz * nz) / dist if dist > 0.0 else 0.0
        gap = max(dist - touch_m, 0.0)
        if into * dt_s < gap:
            return  # this hand does not reach the ball this step
        scale.append(gap / (into * dt_s) if into > 0.0 else 1.0)
    for vel, k in zip(vels, scale, strict=True):
        vel[0] *= k
        vel[1] *= k

"""Pure rules of the hands and the ball (no pybullet).

:class:`~cocreate_ma.world.physics.World` moves the hands kinematically
(:func:`hand_velocity`) and checks the grasp at the control rate; the other
two rules keep both honest between two control steps.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

__all__ = ["closest_approach", "hand_velocity", "stop_at_a_pinched_ball"]


def hand_velocity(
    seat: int,
    x_m: float,
    posture: Sequence[float],
    target: Sequence[float],
    ranges_m: tuple[float, float],
    rates: tuple[float, float],
    gradient: float,
    dt_s: float,
) -> list[float]:
    """World velocity ``[vx, vz]`` of ``seat``'s hand, at world x ``x_m``, for one control step.

    Its ego reach and height (``posture``) each approach ``target`` at
    ``gain`` times the error, within ``±vmax`` posture units per second
    (``rates = (gain, vmax)``), never overshooting within ``dt_s``;
    ``ranges_m`` (the reach and height ranges) turn them into metres, and
    seat 1's reach runs along -x. Heights are above the floor beneath the
    hand (rising ``gradient`` per metre away from the middle), so ``vz``
    follows the floor's rise over the step: exact across the valley's
    crease, unlike the local slope.
    """
    gain, vmax = rates
    vx = _approach(target[0] - posture[0], gain, vmax, dt_s) * ranges_m[0]
    vz = _approach(target[1] - posture[1], gain, vmax, dt_s) * ranges_m[1]
    if seat == 1:
        vx = -vx
    vz += (abs(x_m + vx * dt_s) * gradient - abs(x_m) * gradient) / dt_s
    return [vx, vz]


def _approach(err: float, gain: float, vmax: float, dt: float) -> float:
    vel = min(max(err * gain, -vmax), vmax)
    if abs(vel * dt) > abs(err):  # never overshoot within one control step
        vel = err / dt
    return vel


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

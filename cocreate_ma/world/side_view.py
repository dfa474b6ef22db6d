"""Where a side view puts the world: the frame's layout, the projection, the drawn arms.

A frame of ``size`` pixels has a band at the top (labels, clock) and one at
the bottom (the game caption); between them the world window shows both
bodies and the highest hand, with a margin, at one scale for x and z (world
metres, x right, z up; seat 0 on the left). :meth:`SideView.to_px` and
:meth:`SideView.to_world` map between the two. An arm is drawn as two links
from a shoulder just behind its body's front (:meth:`SideView.shoulder_m`)
to the hand the record puts, the elbow (:meth:`SideView.elbow_m`) hanging as
a seated person's does: it is drawn, not simulated. The drawing itself is
:class:`~cocreate_ma.world.render.Renderer`'s.
"""

from __future__ import annotations

import math

from cocreate_ma.world.config import WorldConfig

__all__ = ["SideView"]


class SideView:
    """The geometry of one world's side view in frames of one size.

    Args:
        config: The world's geometry.
        size: Frame ``(width, height)`` in pixels, at least 32 x 32.
    """

    def __init__(
        self, config: WorldConfig | None = None, size: tuple[int, int] = (640, 360)
    ) -> None:
        self.config = config or WorldConfig()
        self.size = (int(size[0]), int(size[1]))
        if min(self.size) < 32:
            raise ValueError(f"frame size must be at least 32 x 32 pixels, got {self.size}")
        w, h = self.size
        cfg = self.config
        self._band_top = max(14, round(h * 0.12))  # labels and clock
        self._band_bottom = max(12, round(h * 0.09))  # caption
        # World window: both bodies and the highest hand, with a margin.
        self._x_half_m = cfg.seat_distance_m + 0.42
        z_low, z_high = -0.06, max(cfg.height_max_m + cfg.floor_z(cfg.seat_distance_m), 1.1) + 0.1
        usable_h = h - self._band_top - self._band_bottom
        self.scale_px_m = min(w / (2 * self._x_half_m), usable_h / (z_high - z_low))
        self._x0_px = w / 2
        self._z0_px = h - self._band_bottom + z_low * self.scale_px_m
        # The arm's two links reach the farthest hand from the shoulder.
        far = math.hypot(
            cfg.reach_max_m + 0.06, self._shoulder_z_m() - cfg.ball_radius_m + cfg.floor_gradient
        )
        self._link_m = 0.52 * far

    def to_px(self, x_m: float, z_m: float) -> tuple[float, float]:
        """Pixel coordinates of a world point (x right, z up)."""
        return self._x0_px + x_m * self.scale_px_m, self._z0_px - z_m * self.scale_px_m

    def to_world(self, x_px: float, y_px: float) -> tuple[float, float]:
        """World (x, z) of a pixel: the inverse of :meth:`to_px`."""
        return (x_px - self._x0_px) / self.scale_px_m, (self._z0_px - y_px) / self.scale_px_m

    def _shoulder_z_m(self) -> float:
        return 0.72 * self.config.height_max_m + 0.05

    def shoulder_m(self, seat: int) -> tuple[float, float]:
        """World (x, z) of a seat's shoulder, just behind its body's front."""
        sign = -1.0 if seat == 0 else 1.0
        x = sign * (self.config.seat_distance_m + 0.06)
        return x, self.config.floor_z(x) + self._shoulder_z_m()

    def elbow_m(self, seat: int, hand: tuple[float, float]) -> tuple[float, float]:
        """Where the elbow of a two-link arm from the shoulder to ``hand`` is drawn."""
        sx, sz = self.shoulder_m(seat)
        dx, dz = hand[0] - sx, hand[1] - sz
        dist = math.hypot(dx, dz)
        link = self._link_m
        if dist < 1e-9:
            return sx, sz - link
        if dist >= 2 * link:
            return sx + dx / 2, sz + dz / 2
        along = dist / 2
        off = math.sqrt(link * link - along * along)
        ux, uz = dx / dist, dz / dist
        mx, mz = sx + ux * along, sz + uz * along
        # Of the two elbows the lower one, as a seated person's hangs, but
        # kept off the floor (the links then stretch a little: it is a drawing).
        cand = [(mx - uz * off, mz + ux * off), (mx + uz * off, mz - ux * off)]
        ex, ez = min(cand, key=lambda p: p[1])
        return ex, max(ez, self.config.floor_z(ex) + 0.12)

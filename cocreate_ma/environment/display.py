"""What the env's ``render()`` shows: side-view frames, and the ``"human"`` window.

Every frame is drawn by the one :class:`~cocreate_ma.world.render.Renderer`
from the world state, as an RGB ``uint8`` array (``render_mode="rgb_array"``).
In ``"human"`` mode it goes to the one pygame window
(:class:`~cocreate_ma.world.window.Window`) instead, and each frame is
held until the wall clock reaches its simulated time, so the window plays in
real time; after a stall the pace is re-anchored rather than raced to catch
up. The env makes its :class:`Display` on the first ``render()``, so an env
that never renders never loads Pillow or pygame.
"""

from __future__ import annotations

import time
from typing import Any

import numpy as np

from cocreate_ma.world.config import WorldConfig
from cocreate_ma.world.render import Renderer, state_row
from cocreate_ma.world.state import WorldState

__all__ = ["Display"]


class Display:
    """An env's frames, and in ``"human"`` mode its window.

    A pickled or copied display has no window (and no pace): it opens its
    own on its first frame.

    Args:
        mode: ``"rgb_array"`` or ``"human"``.
        config: The world's geometry.
        size: Frame ``(width, height)`` in pixels.
        duration_s: The episode's length, shown after the clock.
    """

    def __init__(
        self, mode: str, config: WorldConfig, size: tuple[int, int], duration_s: float
    ) -> None:
        self.mode = mode
        self.size = size
        self.renderer = Renderer(config, size, duration_s=duration_s)
        self._window: Any = None
        self._pace_origin: float | None = None

    def render(self, state: WorldState) -> np.ndarray | None:
        """The frame of ``state`` (``"rgb_array"``), or None once it is in the window."""
        frame: np.ndarray = self.renderer.draw(state_row(state))
        if self.mode == "rgb_array":
            return frame
        self._show(frame)
        self._pace(state.t_s)
        return None

    def _show(self, frame: np.ndarray) -> None:
        if self._window is None:
            from cocreate_ma.world.window import Window

            self._window = Window(self.size, "cocreate_ma")
        self._window.show(frame)
        self._window.pump()  # the events stay on the queue for the caller

    def _pace(self, t_s: float) -> None:
        # Hold each frame until the wall clock reaches its simulated time, so a
        # window plays in real time; re-anchor after a stall instead of racing
        # to catch up (the time lost is lost, the pace is kept).
        now = time.perf_counter()
        if self._pace_origin is None or t_s == 0.0:
            self._pace_origin = now - t_s
        wait = self._pace_origin + t_s - now
        if wait > 0:
            time.sleep(wait)
        elif wait < -0.25:
            self._pace_origin = now - t_s

    def close(self) -> None:
        """Close the window, if one is open (the next frame opens another)."""
        if self._window is not None:
            self._window.close()
            self._window = None
        self._pace_origin = None

    def __getstate__(self) -> dict[str, Any]:
        state = self.__dict__.copy()
        state["_window"] = None
        state["_pace_origin"] = None
        return state

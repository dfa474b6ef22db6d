"""The one pygame window of the package: rendered frames in, input events out.

The env's ``render_mode="human"``, ``cocreate replay`` and ``cocreate play``
each show :mod:`.render`'s frames in a :class:`Window`; what they do with the
window's events (nothing, pause and jump, a person's input) is theirs.
pygame is imported only when a window opens, so nothing else needs SDL.
"""

from __future__ import annotations

import os
from types import ModuleType, TracebackType
from typing import Any

import numpy as np

#: What to install when pygame is missing.
NEEDS_PYGAME = "a window needs pygame-ce: pip install 'cocreate_ma[human]'"


def load_pygame() -> ModuleType:
    """pygame, imported without its banner on stdout.

    Raises:
        RuntimeError: pygame-ce is not installed (the message says how to install it).
    """
    os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")
    try:
        import pygame
    except ImportError as exc:  # pragma: no cover - depends on the install
        raise RuntimeError(NEEDS_PYGAME) from exc
    return pygame


class Window:
    """A pygame window showing RGB frames, left as pygame was found when closed.

    Opening it initialises pygame if nothing had; closing it then quits
    pygame, and otherwise only closes the display, so a caller's own use of
    pygame (a game pad opened before the window) outlives the window.

    Args:
        size: Width and height in pixels.
        caption: The window's title.

    Raises:
        pygame.error: SDL cannot open a window (no display).
    """

    def __init__(self, size: tuple[int, int], caption: str) -> None:
        self.pygame: Any = load_pygame()
        self._owns_pygame = not self.pygame.get_init()
        self.pygame.init()
        try:
            self.screen = self.pygame.display.set_mode((int(size[0]), int(size[1])))
        except BaseException:
            self.close()
            raise
        self.pygame.display.set_caption(caption)

    def show(self, frame: np.ndarray) -> None:
        """Put an ``(height, width, 3)`` uint8 frame on the window, at its top left."""
        h, w = frame.shape[:2]
        surface = self.pygame.image.frombuffer(frame.tobytes(), (w, h), "RGB")
        self.screen.blit(surface, (0, 0))
        self.pygame.display.flip()

    def events(self) -> list[Any]:
        """The input events since the last call (taken off SDL's queue)."""
        return list(self.pygame.event.get())

    def pump(self) -> None:
        """Keep the window responsive without taking any event off the queue."""
        self.pygame.event.pump()

    def close(self) -> None:
        """Close the window (and quit pygame if the window initialised it); idempotent."""
        if self._owns_pygame:
            self.pygame.quit()
        else:
            self.pygame.display.quit()
        self._owns_pygame = False

    def __enter__(self) -> Window:
        return self

    def __exit__(
        self,
        kind: type[BaseException] | None,
        value: BaseException | None,
        traceback: TracebackType | None,
    ) -> None:
        self.close()

"""The one pygame window: frames shown as drawn, pygame left as it was found (dummy SDL)."""

from __future__ import annotations

import numpy as np
import pygame
import pytest

from cocreate_ma.world.window import Window


def frame(width=64, height=48):
    rng = np.random.default_rng(0)
    return rng.integers(0, 256, (height, width, 3), dtype=np.uint8)


def test_a_frame_is_shown_pixel_for_pixel_and_the_title_set():
    shown = frame()
    with Window((64, 48), "a title") as window:
        window.show(shown)
        on_screen = pygame.surfarray.array3d(pygame.display.get_surface())
        assert pygame.display.get_caption()[0] == "a title"
    np.testing.assert_array_equal(np.transpose(on_screen, (1, 0, 2)), shown)


def test_closing_leaves_pygame_as_it_was_found():
    pygame.quit()
    with Window((32, 24), "owned"):
        assert pygame.get_init()
    assert not pygame.get_init()  # it initialised pygame, so it quit it
    pygame.init()
    try:
        with Window((32, 24), "borrowed"):
            pass
        assert pygame.get_init() and not pygame.display.get_init()  # only the display went
    finally:
        pygame.quit()


def test_events_are_taken_and_pump_leaves_them():
    with Window((32, 24), "events") as window:
        window.events()
        pygame.event.post(pygame.event.Event(pygame.USEREVENT, n=1))
        window.pump()
        assert [e.n for e in window.events() if e.type == pygame.USEREVENT] == [1]


def test_a_play_window_without_a_display_is_one_play_error(monkeypatch):
    from cocreate_ma.live import play_window
    from cocreate_ma.world.render import Renderer

    def no_display(size):
        raise pygame.error("no available video device")

    monkeypatch.setattr(pygame.display, "set_mode", no_display)
    with pytest.raises(play_window.PlayError, match=r"cannot open a window .*SDL_VIDEODRIVER"):
        play_window._Window(Renderer(size=(64, 48)), False, (64, 48))
    assert not pygame.get_init()  # the failed window quit the pygame it initialised

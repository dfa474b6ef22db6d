"""Conformance checks and scripted performances for plugin authors (use them in your tests).

Owns the scripted performances of games in the real env (:mod:`.scripts`:
:func:`perform`, :class:`Scripted`, :data:`CLOSED`, :data:`OPEN`), the
conformance check of a player (:mod:`.players`: :func:`check_player`) and
that of a game detector (:mod:`.detectors`: :func:`check_detector`,
:func:`mirror_trajectory`); this package re-exports what plugin authors call.
Every check raises ``AssertionError`` with a message that says what broke.
May import :mod:`cocreate_ma.analysis` and below.
"""

from cocreate_ma.testing.detectors import check_detector, mirror_trajectory
from cocreate_ma.testing.players import check_player
from cocreate_ma.testing.scripts import (
    CLOSED,
    OPEN,
    Game,
    Posture,
    Scripted,
    Segment,
    perform,
    swap_seats,
)

__all__ = [
    "CLOSED",
    "OPEN",
    "Game",
    "Posture",
    "Scripted",
    "Segment",
    "check_detector",
    "check_player",
    "mirror_trajectory",
    "perform",
    "swap_seats",
]

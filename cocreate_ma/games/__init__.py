"""The emergent-game catalogue: detectors by name, and discovery of new ones.

``detect(trajectory)`` runs every registered detector and the motif
discovery, and returns a :class:`Catalogue`. A detector is a function
``detect(trajectory) -> list[Detection]``; register yours with
:func:`register`, or from another package through the entry-point group
``cocreate_ma.games`` (see ``games/_template.py`` and
``cocreate_ma.testing.check_detector``).
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from dataclasses import dataclass
from importlib import metadata
from typing import Any

from cocreate_ma.games import complementary, drop_take, feint, passing, rolling
from cocreate_ma.games.base import Cycle, Detection
from cocreate_ma.games.motifs import Candidate, discover
from cocreate_ma.trajectory import Trajectory

__all__ = [
    "DETECTORS",
    "Candidate",
    "Catalogue",
    "Cycle",
    "Detection",
    "detect",
    "register",
]

Detector = Callable[[Trajectory], list[Detection]]
ENTRY_POINT_GROUP = "cocreate_ma.games"

#: Named detectors, in catalogue order.
DETECTORS: dict[str, Detector] = {
    m.NAME: m.detect for m in (passing, rolling, drop_take, feint, complementary)
}


def register(name: str, detector: Detector) -> None:
    """Add (or replace) a named detector."""
    if not callable(detector):
        raise TypeError(f"detector {name!r} must be callable")
    DETECTORS[name] = detector


def _all_detectors() -> dict[str, Detector]:
    found = dict(DETECTORS)
    for ep in metadata.entry_points(group=ENTRY_POINT_GROUP):
        found.setdefault(ep.name, ep.load())
    return found


@dataclass(frozen=True)
class Catalogue:
    """What emerged in one session.

    Attributes:
        detections: Every run of a named game (reciprocated or not).
        candidates: Recurring motifs; those with ``matches`` None are new.
    """

    detections: tuple[Detection, ...]
    candidates: tuple[Candidate, ...]

    def games(self, reciprocated_only: bool = True) -> list[Detection]:
        """The detections (by default only reciprocated ones)."""
        return [d for d in self.detections if d.reciprocated or not reciprocated_only]

    def reciprocated(self, game: str) -> bool:
        """Whether ``game`` was reciprocated at least once."""
        return any(d.game == game and d.reciprocated for d in self.detections)

    def as_dict(self) -> dict[str, Any]:
        """Plain data (for ``--json``)."""
        return {
            "detections": [d.as_dict() for d in self.detections],
            "candidates": [c.as_dict() for c in self.candidates],
        }


def detect(
    trajectory: Trajectory, games: Iterable[str] | None = None, discover_motifs: bool = True
) -> Catalogue:
    """Run the named detectors (all by default) and the motif discovery."""
    detectors = _all_detectors()
    names = list(detectors) if games is None else list(games)
    unknown = [n for n in names if n not in detectors]
    if unknown:
        raise KeyError(f"unknown game(s) {unknown}; known: {sorted(detectors)}")
    found: list[Detection] = []
    for name in names:
        found.extend(detectors[name](trajectory))
    found.sort(key=lambda d: (d.start_s, d.game))
    candidates = tuple(discover(trajectory, found)) if discover_motifs else ()
    return Catalogue(tuple(found), candidates)

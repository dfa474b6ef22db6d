"""The emergent-game catalogue: detectors by name, and discovery of new ones.

``detect(trajectory)`` runs every registered detector and the motif
discovery, and returns a :class:`Catalogue`. A detector is a function
``detect(trajectory) -> list[Detection]``; register yours with
:func:`register`, or from another package through the entry-point group
``cocreate_ma.games`` (see ``games/_template.py`` and
``cocreate_ma.testing.check_detector``), or load one by ``"module:attr"``
with :func:`load` (``cocreate games TRAJ --detector module:attr``).

A plugin that fails to load never stops the catalogue: :func:`detect` skips
it and names it, where it came from and why in ``Catalogue.skipped`` (one
line each), so a run still writes its records. :func:`load` raises
:class:`DetectorError` with the same one line.
"""

from __future__ import annotations

import importlib
import os
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from importlib import metadata
from typing import Any

from cocreate_ma.games import complementary, drop_take, feint, passing, rolling
from cocreate_ma.games.base import Cycle, Detection
from cocreate_ma.games.motifs import Candidate, discover
from cocreate_ma.players import registry as roster
from cocreate_ma.record.trajectory import Trajectory

__all__ = [
    "DETECTORS",
    "Candidate",
    "Catalogue",
    "Cycle",
    "Detection",
    "DetectorError",
    "available",
    "detect",
    "load",
    "names",
    "register",
]

Detector = Callable[[Trajectory], list[Detection]]
ENTRY_POINT_GROUP = "cocreate_ma.games"

#: Named detectors, in catalogue order.
DETECTORS: dict[str, Detector] = {
    m.NAME: m.detect for m in (passing, rolling, drop_take, feint, complementary)
}
#: The detectors this package ships: an error in one of them is a bug and is
#: raised; a plugin's is contained (see :func:`detect`).
BUNDLED: dict[str, Detector] = dict(DETECTORS)


def register(name: str, detector: Detector) -> None:
    """Add (or replace) a named detector."""
    if not callable(detector):
        raise TypeError(f"detector {name!r} must be callable")
    DETECTORS[name] = detector


class DetectorError(ValueError):
    """A detector plugin that cannot be loaded; the message is one line."""


def load(target: str) -> tuple[str, Detector]:
    """Load a detector named ``"module:attr"``; return its name and the function.

    The name is the module's ``NAME`` if it has one (as the bundled detector
    modules and the template do), else ``target``. The module is looked up
    as a player's is: on ``sys.path``, then in the plugin directories
    (``--plugin-path``, ``COCREATE_PLUGIN_PATH``) and the working directory
    (:func:`cocreate_ma.players.registry.plugin_search_path`).

    Raises:
        DetectorError: One line naming the detector, where it was looked
            for and why it failed.
    """
    module_name, sep, attr = target.partition(":")
    if not sep or not module_name or not attr:
        raise DetectorError(f"detector {target!r}: expected 'module:attr' (e.g. mygames:detect)")
    try:
        with roster.importable():
            module = importlib.import_module(module_name)
    except Exception as exc:  # the plugin's own code runs on import
        where = os.pathsep.join(map(str, roster.plugin_search_path()))
        raise DetectorError(
            f"detector {target!r} (module:attr, looked up on sys.path and {where}) "
            f"failed to import: {roster.cause(exc)}"
        ) from exc
    obj: Any = module
    for part in attr.split("."):
        if not hasattr(obj, part):
            raise DetectorError(
                f"detector {target!r}: module {module_name!r} "
                f"({getattr(module, '__file__', '?')}) has no attribute {attr!r}"
            )
        obj = getattr(obj, part)
    if not callable(obj):
        raise DetectorError(f"detector {target!r} is a {type(obj).__name__}, not a function")
    name = getattr(module, "NAME", None)
    return (name if isinstance(name, str) and name else target), obj


def _load_entry_point(ep: metadata.EntryPoint) -> Detector:
    plugin = f"detector plugin {ep.name!r} ({roster.entry_point_origin(ep, ENTRY_POINT_GROUP)})"
    try:
        loaded = ep.load()
    except Exception as exc:  # a plugin's own import error
        raise DetectorError(f"{plugin} failed to load: {roster.cause(exc)}") from exc
    if not callable(loaded):
        raise DetectorError(f"{plugin} is a {type(loaded).__name__}, not a function")
    return loaded  # type: ignore[no-any-return]


def _all_detectors() -> tuple[dict[str, Detector], list[str]]:
    """Registered detectors and loadable entry-point plugins; one line per failure."""
    found = dict(DETECTORS)
    failures = []
    for ep in metadata.entry_points(group=ENTRY_POINT_GROUP):
        if ep.name in found:
            continue
        try:
            found[ep.name] = _load_entry_point(ep)
        except DetectorError as exc:
            failures.append(str(exc))
    return found, failures


def names() -> list[str]:
    """Every detector's name: the registered ones, then the loadable entry-point plugins."""
    return list(_all_detectors()[0])


def available() -> list[tuple[str, str, str]]:
    """Every detector: (name, where it comes from, its first docstring line or the failure)."""
    import inspect

    rows = []
    for name, fn in DETECTORS.items():
        module = inspect.getmodule(fn)
        origin = f"{fn.__module__}:{getattr(fn, '__qualname__', '?')}"
        doc = inspect.getdoc(module) if module is not None else None
        doc = doc or inspect.getdoc(fn) or ""
        rows.append((name, origin, doc.splitlines()[0] if doc else ""))
    for ep in metadata.entry_points(group=ENTRY_POINT_GROUP):
        if ep.name in DETECTORS:
            continue
        try:
            fn = _load_entry_point(ep)
        except DetectorError as exc:
            rows.append((ep.name, ep.value, f"(unavailable: {exc})"))
            continue
        doc = inspect.getdoc(inspect.getmodule(fn)) or inspect.getdoc(fn) or ""
        rows.append((ep.name, ep.value, doc.splitlines()[0] if doc else ""))
    return rows


@dataclass(frozen=True)
class Catalogue:
    """What emerged in one session.

    Attributes:
        detections: Every run of a named game (reciprocated or not).
        candidates: Recurring motifs; those with ``matches`` None are new.
        skipped: Detector plugins that failed to load or to run on this
            record, one line each (name, origin, cause); their games were
            not looked for.
        failed: The names of the registered detectors among them that
            failed on this record.
    """

    detections: tuple[Detection, ...]
    candidates: tuple[Candidate, ...]
    skipped: tuple[str, ...] = ()
    failed: tuple[str, ...] = ()

    def games(self, reciprocated_only: bool = True) -> list[Detection]:
        """The detections (by default only reciprocated ones)."""
        return [d for d in self.detections if d.reciprocated or not reciprocated_only]

    def reciprocated(self, game: str) -> bool:
        """Whether ``game`` was reciprocated at least once."""
        return any(d.game == game and d.reciprocated for d in self.detections)

    def as_dict(self) -> dict[str, Any]:
        """Plain data (for ``--json``)."""
        out: dict[str, Any] = {
            "detections": [d.as_dict() for d in self.detections],
            "candidates": [c.as_dict() for c in self.candidates],
        }
        if self.skipped:
            out["skipped_detectors"] = list(self.skipped)
        return out


def detect(
    trajectory: Trajectory, games: Iterable[str] | None = None, discover_motifs: bool = True
) -> Catalogue:
    """Run the named detectors (all by default) and the motif discovery.

    Entry-point plugins that fail to load, and plugins (registered or entry
    points) that raise or return something else than a list of
    :class:`Detection`, are skipped and listed in ``Catalogue.skipped``; a
    bundled detector's error is raised.

    Raises:
        KeyError: A name in ``games`` that no detector has.
    """
    detectors, skipped = _all_detectors()
    names = list(detectors) if games is None else list(games)
    unknown = [n for n in names if n not in detectors]
    if unknown:
        raise KeyError(f"unknown game(s) {unknown}; known: {sorted(detectors)}")
    found: list[Detection] = []
    failed: list[str] = []
    for name in names:
        if detectors[name] is BUNDLED.get(name):
            found.extend(detectors[name](trajectory))
            continue
        origin = f"{getattr(detectors[name], '__module__', '?')}:"
        origin += getattr(detectors[name], "__qualname__", "?")
        try:
            got = detectors[name](trajectory)
        except Exception as exc:  # a plugin's own error: contained, reported
            skipped.append(f"detector {name!r} ({origin}) failed: {roster.cause(exc)}")
            failed.append(name)
            continue
        if not isinstance(got, list) or not all(isinstance(d, Detection) for d in got):
            skipped.append(
                f"detector {name!r} ({origin}) returned {type(got).__name__}, "
                "not a list of Detection"
            )
            failed.append(name)
            continue
        found.extend(got)
    found.sort(key=lambda d: (d.start_s, d.game))
    candidates = tuple(discover(trajectory, found)) if discover_motifs else ()
    return Catalogue(tuple(found), candidates, tuple(skipped), tuple(failed))

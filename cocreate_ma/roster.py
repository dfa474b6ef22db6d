"""Scenario seats -> Player objects.

A seat names its player in one of three ways, tried in this order:

1. an alias bundled here (``"responsive_passer"``);
2. ``"module:attr"``, any importable class or factory (``"mypkg.bots:Bot"``);
3. an alias that a third-party package adds through the entry-point group
   ``cocreate_ma.players`` (looked up lazily, only when 1 does not know the
   name, so a broken plugin never slows down or breaks the bundled ones).

Every player is built with keyword parameters only; unknown parameters are
an error naming the nearest valid one.
"""

from __future__ import annotations

import difflib
import importlib
import inspect
from collections.abc import Callable, Mapping
from importlib import metadata
from typing import Any

from cocreate_ma.interfaces import Player

ENTRY_POINT_GROUP = "cocreate_ma.players"

#: Bundled aliases: name -> "module:attr".
ALIASES: dict[str, str] = {
    "cocreation_agent": "cocreate_ma.agent:CoCreationAgent",
    "no_habituation_agent": "partners.baselines:no_habituation_agent",
    "random": "partners.baselines:RandomPlayer",
    "still": "partners.baselines:Still",
    "responsive_passer": "partners.passer:ResponsivePasser",
    "roller": "partners.roller:Roller",
    "picker": "partners.picker:Picker",
    "reacher": "partners.reacher:Reacher",
    "counterpoint": "partners.counterpoint:Counterpoint",
    "waiter": "partners.waiter:Waiter",
    "naive_participant": "partners.naive:NaiveParticipant",
    "replay": "partners.replay:ReplayPlayer",
}


class PlayerError(ValueError):
    """A player name that cannot be resolved, or parameters it does not take."""


def _entry_points() -> dict[str, metadata.EntryPoint]:
    return {ep.name: ep for ep in metadata.entry_points(group=ENTRY_POINT_GROUP)}


def _import(target: str) -> Callable[..., Player]:
    module_name, _, attr = target.partition(":")
    if not module_name or not attr:
        raise PlayerError(f"{target!r} is not of the form 'module:attr'")
    try:
        module = importlib.import_module(module_name)
    except ImportError as exc:
        raise PlayerError(f"cannot import module {module_name!r} for {target!r}: {exc}") from exc
    obj: Any = module
    for part in attr.split("."):
        try:
            obj = getattr(obj, part)
        except AttributeError:
            raise PlayerError(f"module {module_name!r} has no attribute {attr!r}") from None
    if not callable(obj):
        raise PlayerError(f"{target!r} is not a class or factory")
    return obj  # type: ignore[no-any-return]


def resolve(name: str) -> Callable[..., Player]:
    """The class or factory a player name stands for.

    Raises:
        PlayerError: The name is unknown (the message suggests near names) or
            its target cannot be imported.
    """
    if name in ALIASES:
        return _import(ALIASES[name])
    if ":" in name:
        return _import(name)
    plugins = _entry_points()
    if name in plugins:
        try:
            loaded = plugins[name].load()
        except Exception as exc:  # a plugin's own import error
            raise PlayerError(f"player plugin {name!r} failed to load: {exc}") from exc
        if not callable(loaded):
            raise PlayerError(f"player plugin {name!r} is not a class or factory")
        return loaded  # type: ignore[no-any-return]
    known = sorted({*ALIASES, *plugins})
    near = difflib.get_close_matches(name, known, n=3)
    hint = f"; did you mean {', '.join(map(repr, near))}?" if near else ""
    raise PlayerError(f"unknown player {name!r}{hint} (see `cocreate players`)")


def available() -> dict[str, str]:
    """Every alias (bundled and plugins) -> what it points to."""
    out = dict(ALIASES)
    for name, ep in _entry_points().items():
        out.setdefault(name, ep.value)
    return out


def accepted_params(factory: Callable[..., Any]) -> set[str] | None:
    """Keyword parameters ``factory`` accepts; None if it takes any (``**kwargs``).

    Follows ``**kwargs`` up a class's bases, so a subclass that passes its
    extra keywords on to its base accepts the base's parameters too.
    """
    classes = list(factory.__mro__) if inspect.isclass(factory) else [factory]
    names: set[str] = set()
    for cls in classes:
        func = cls.__init__ if inspect.isclass(cls) else cls
        if func is object.__init__:
            return names
        try:
            params = inspect.signature(func).parameters
        except (TypeError, ValueError):
            return None
        names |= {
            n
            for n, p in params.items()
            if p.kind in (p.POSITIONAL_OR_KEYWORD, p.KEYWORD_ONLY) and n != "self"
        }
        if not any(p.kind is p.VAR_KEYWORD for p in params.values()):
            return names
    return None


def check_params(factory: Callable[..., Any], params: Mapping[str, Any]) -> None:
    """Raise PlayerError naming an unknown parameter and the nearest valid one."""
    accepted = accepted_params(factory)
    if accepted is None:
        return
    for key in params:
        if key not in accepted:
            near = difflib.get_close_matches(key, sorted(accepted), n=1)
            hint = f"; did you mean {near[0]!r}?" if near else ""
            valid = ", ".join(sorted(accepted)) or "none"
            raise PlayerError(f"unknown parameter {key!r}{hint} (valid: {valid})")


def build(name: str, params: Mapping[str, Any] | None = None) -> Player:
    """Resolve ``name`` and build the player with ``params``.

    Raises:
        PlayerError: Unknown name or parameter, or the player rejected a
            parameter value (its own message is kept).
    """
    params = dict(params or {})
    factory = resolve(name)
    check_params(factory, params)
    try:
        player = factory(**params)
    except (TypeError, ValueError) as exc:
        raise PlayerError(f"{name}: {exc}") from exc
    missing = [m for m in ("reset", "act", "observe") if not callable(getattr(player, m, None))]
    if missing:
        raise PlayerError(f"{name!r} does not make a Player: it has no {', '.join(missing)}()")
    return player

"""Scenario seats -> Player objects.

A seat names its player in one of three ways, tried in this order:

1. an alias bundled here (``"responsive_passer"``);
2. ``"module:attr"``, an importable Player class or marked factory
   (``"mypkg.bots:Bot"``);
3. an alias that a third-party package adds through the entry-point group
   ``cocreate_ma.players`` (looked up lazily, only when 1 does not know the
   name, so a broken plugin never slows down or breaks the bundled ones).

**Trust.** Naming a module imports it, and importing runs its code: a
scenario file that names ``"module:attr"`` is trusted like code. What the
name may point to is checked before anything is called: a class with
``reset``, ``act`` and ``observe`` (the :class:`~cocreate_ma.players.contracts.Player`
contract), or a function marked with :func:`player_factory`. Anything else
(``"os:system"``, ``"subprocess:Popen"``) is refused without being called.
Bundled aliases import only this package and ``partners``.

Modules named by ``"module:attr"`` are looked up on ``sys.path``, then in the
directories given by :func:`plugin_path` (the CLI's ``--plugin-path``), then
in those of ``COCREATE_PLUGIN_PATH`` (``os.pathsep``-separated), then in the
working directory; :func:`plugin_search_path` lists them.

Every player is built with keyword parameters only; unknown parameters are
an error naming the nearest valid one.
"""

from __future__ import annotations

import contextlib
import importlib
import inspect
import os
import sys
from collections.abc import Callable, Iterator, Mapping, Sequence
from importlib import metadata
from pathlib import Path
from typing import Any, TypeVar

from cocreate_ma.players.contracts import Player, contract_problems
from cocreate_ma.suggest import did_you_mean

ENTRY_POINT_GROUP = "cocreate_ma.players"
PLUGIN_PATH_VAR = "COCREATE_PLUGIN_PATH"
FACTORY_MARK = "__cocreate_factory__"

#: Bundled aliases: name -> "module:attr".
ALIASES: dict[str, str] = {
    "cocreation_agent": "cocreate_ma.agent:CoCreationAgent",
    "no_habituation_agent": "partners.baselines:no_habituation_agent",
    "random": "partners.baselines:RandomPlayer",
    "clock": "partners.baselines:Clock",
    "still": "partners.baselines:Still",
    "ceiling_passer": "partners.baselines:CeilingPasser",
    "responsive_passer": "partners.passer:ResponsivePasser",
    "roller": "partners.roller:Roller",
    "picker": "partners.picker:Picker",
    "reacher": "partners.reacher:Reacher",
    "counterpoint": "partners.counterpoint:Counterpoint",
    "waiter": "partners.waiter:Waiter",
    "naive_participant": "partners.naive:NaiveParticipant",
    "replay": "partners.replay:ReplayPlayer",
    "person": "cocreate_ma.live.person:Person",
}

_F = TypeVar("_F", bound=Callable[..., Any])
_extra_dirs: list[Path] = []


class PlayerError(ValueError):
    """A player name that cannot be resolved, or parameters it does not take."""


def player_factory(func: _F) -> _F:
    """Mark a function as a player factory, so a scenario may name it.

    A scenario's ``"module:attr"`` may point to a Player class or to a
    function marked this way; an unmarked function is refused unread, so a
    file cannot make the roster call ``os.system`` or the like.
    """
    setattr(func, FACTORY_MARK, True)
    return func


def plugin_search_path() -> list[Path]:
    """Where ``"module:attr"`` modules are looked for beyond ``sys.path``.

    In order: the directories of an enclosing :func:`plugin_path`, those of
    ``COCREATE_PLUGIN_PATH``, and the working directory.
    """
    from_env = [Path(p) for p in os.environ.get(PLUGIN_PATH_VAR, "").split(os.pathsep) if p]
    return [*_extra_dirs, *from_env, Path.cwd()]


@contextlib.contextmanager
def plugin_path(directories: Sequence[str | os.PathLike[str]] = ()) -> Iterator[list[Path]]:
    """Add ``directories`` to :func:`plugin_search_path` within the block.

    Yields:
        The whole search path, for messages.
    """
    added = [Path(d) for d in directories]
    _extra_dirs[:0] = added
    try:
        yield plugin_search_path()
    finally:
        del _extra_dirs[: len(added)]


@contextlib.contextmanager
def importable() -> Iterator[None]:
    """Make :func:`plugin_search_path` importable within the block.

    The directories go after ``sys.path``, so a plugin file never shadows an
    installed package, and are removed again afterwards.
    """
    added = [str(d) for d in plugin_search_path() if str(d) not in sys.path]
    sys.path.extend(added)
    try:
        yield
    finally:
        for entry in added:
            with contextlib.suppress(ValueError):
                sys.path.remove(entry)


def cause(exc: BaseException) -> str:
    """An exception in one line: its type and the first line of its text."""
    text = str(exc).splitlines()[0] if str(exc) else ""
    return f"{type(exc).__name__}: {text}" if text else type(exc).__name__


def entry_point_origin(ep: metadata.EntryPoint, group: str) -> str:
    """Where a plugin came from: its entry point, group and distribution."""
    dist = getattr(ep, "dist", None)
    package = f" of {dist.name} {dist.version}" if dist is not None else ""
    return f"entry point {ep.value!r} in group {group!r}{package}"


def _entry_points() -> dict[str, metadata.EntryPoint]:
    return {ep.name: ep for ep in metadata.entry_points(group=ENTRY_POINT_GROUP)}


def _import(target: str, plugins: bool = True) -> Any:
    module_name, _, attr = target.partition(":")
    if not module_name or not attr:
        raise PlayerError(f"{target!r} is not of the form 'module:attr'")
    try:
        # Bundled aliases are looked up on sys.path alone: a file in the
        # working directory never stands in for this package's own modules.
        with importable() if plugins else contextlib.nullcontext():
            module = importlib.import_module(module_name)
    except ImportError as exc:
        where = os.pathsep.join(map(str, plugin_search_path()))
        raise PlayerError(
            f"cannot import module {module_name!r} for {target!r}: {exc} "
            f"(searched sys.path and {where})"
        ) from exc
    obj: Any = module
    for part in attr.split("."):
        try:
            obj = getattr(obj, part)
        except AttributeError:
            raise PlayerError(f"module {module_name!r} has no attribute {attr!r}") from None
    return obj


def is_factory(obj: Any) -> bool:
    """Whether ``obj`` is a function marked with :func:`player_factory`."""
    return not inspect.isclass(obj) and callable(obj) and getattr(obj, FACTORY_MARK, False) is True


def _checked(name: str, obj: Any, trusted: bool) -> Callable[..., Player]:
    """``obj`` if it may be called to make a player; checked without calling it."""
    if not callable(obj):
        raise PlayerError(f"{name!r} is not a class or factory")
    if inspect.isclass(obj):
        problems = contract_problems(obj)
        if problems:
            raise PlayerError(f"{name!r} is not a Player class: {'; '.join(problems)}")
    elif not (trusted or is_factory(obj)):
        raise PlayerError(
            f"{name!r} is neither a Player class (reset, act, observe) nor a factory marked "
            "with @cocreate_ma.players.registry.player_factory; refused without calling it"
        )
    return obj  # type: ignore[no-any-return]


def resolve(name: str) -> Callable[..., Player]:
    """The class or factory a player name stands for, checked before any call.

    Raises:
        PlayerError: The name is unknown (the message suggests near names),
            its target cannot be imported, or it is neither a Player class nor
            a marked factory.
    """
    if name in ALIASES:
        return _checked(name, _import(ALIASES[name], plugins=False), trusted=True)
    if ":" in name:
        return _checked(name, _import(name), trusted=False)
    plugins = _entry_points()
    if name in plugins:
        try:
            with importable():
                loaded = plugins[name].load()
        except Exception as exc:  # a plugin's own import error
            origin = entry_point_origin(plugins[name], ENTRY_POINT_GROUP)
            raise PlayerError(
                f"player plugin {name!r} ({origin}) failed to load: {cause(exc)}"
            ) from exc
        return _checked(f"player plugin {name}", loaded, trusted=False)
    known = sorted({*ALIASES, *plugins})
    hint = did_you_mean(name, known, n=3)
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
            hint = did_you_mean(key, accepted)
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
    except Exception as exc:  # e.g. AttributeError on a parameter of the wrong kind
        raise PlayerError(f"{name}: {type(exc).__name__}: {exc}") from exc
    problems = contract_problems(player)
    if problems:
        raise PlayerError(f"{name!r} does not make a Player: {'; '.join(problems)}")
    return player

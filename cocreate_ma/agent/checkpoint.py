"""Agent checkpoints: a co-creation agent's whole state in one ``.npz`` file.

The file holds no pickled objects. Its ``meta`` entry is JSON: the format tag
(:data:`FORMAT`), the configuration (``dataclasses.asdict``), the generator's
bit-generator state and every plain attribute of the agent and of each rule
type (clocks, current action, decision info, action history, ...). Every other
entry is an array: the agent's array attributes under ``agent/``, each rule
type's under ``rule{k}/``, and the memory's and habit trace's state dicts
under ``rule{k}/memory/`` and ``rule{k}/habit/``. A restored agent continues
exactly as the saved one would.

A new attribute of the agent or of a rule type is stored without a change
here, provided it is an array or JSON-serialisable (saving refuses anything
else, so no state is left out silently).
"""

from __future__ import annotations

import dataclasses
import json
import math
import os
from typing import TYPE_CHECKING, Any

import numpy as np

from cocreate_ma.agent.config import AgentConfig, RuleSpec
from cocreate_ma.agent.density import KernelMemory
from cocreate_ma.agent.memory.config import from_saved

if TYPE_CHECKING:
    from cocreate_ma.agent.agent import CoCreationAgent

__all__ = ["FORMAT", "load", "save"]

#: The checkpoint format tag; :func:`load` refuses any other.
FORMAT = "cocreate_ma.agent.CoCreationAgent/1"

#: Agent attributes rebuilt from the configuration, hence not stored.
_DERIVED = {"config", "rng", "_rules", "_h", "_grid", "info_fields"}
#: Settings older versions had, with the values under which they behaved as
#: this version does: a checkpoint with one of those loads, any other is refused.
_REMOVED: dict[str, tuple[Any, ...]] = {"trust_prior": (0.0,)}
_REMOVED_MEMORY: dict[str, tuple[Any, ...]] = {
    "estimator": ("loo",),
    "truncation": (25.0, math.inf),
}
#: Rule-type attributes rebuilt from the configuration or stored as state dicts.
_RULE_DERIVED = {"spec", "ctx_idx", "resp_idx", "memory", "habit"}


def _plain_state(
    obj: object, skip: set[str], prefix: str
) -> tuple[dict[str, Any], dict[str, np.ndarray]]:
    """Split ``obj``'s attributes (but ``skip``) into JSON values and arrays.

    Raises:
        TypeError: An attribute is neither an array nor JSON-serialisable
            (so a new kind of state cannot be silently left out).
    """
    plain: dict[str, Any] = {}
    arrays: dict[str, np.ndarray] = {}
    for name, value in vars(obj).items():
        if name in skip:
            continue
        if isinstance(value, np.ndarray):
            arrays[prefix + name] = value
            continue
        try:
            json.dumps(value)
        except (TypeError, ValueError) as exc:
            raise TypeError(f"cannot checkpoint attribute {name!r}: {exc}") from exc
        plain[name] = value
    return plain, arrays


def _restore_plain(
    obj: object, plain: dict[str, Any], arrays: dict[str, np.ndarray], prefix: str
) -> None:
    for name, value in plain.items():
        setattr(obj, name, value)
    for key, value in arrays.items():
        if key.startswith(prefix) and "/" not in key[len(prefix) :]:
            setattr(obj, key[len(prefix) :], np.array(value))


def _sub_state(arrays: dict[str, np.ndarray], prefix: str) -> dict[str, np.ndarray]:
    """The entries under ``prefix``, with ``prefix`` cut off their keys."""
    return {key[len(prefix) :]: v for key, v in arrays.items() if key.startswith(prefix)}


def save(agent: CoCreationAgent, path: str | os.PathLike[str]) -> None:
    """Write ``agent``'s whole state to ``path`` (see the module doc).

    Args:
        agent: The agent.
        path: File to write (any name; nothing is appended).

    Raises:
        TypeError: Some attribute cannot be stored without pickling.
    """
    plain, arrays = _plain_state(agent, _DERIVED, "agent/")
    rules = []
    for k, rule in enumerate(agent._rules):
        rule_plain, rule_arrays = _plain_state(rule, _RULE_DERIVED, f"rule{k}/")
        rules.append(rule_plain)
        arrays.update(rule_arrays)
        for key, value in rule.memory.state_dict().items():
            arrays[f"rule{k}/memory/{key}"] = value
        for key, value in rule.habit.state_dict().items():
            arrays[f"rule{k}/habit/{key}"] = value
    meta = {
        "format": FORMAT,
        "config": dataclasses.asdict(agent.config),
        "rng": agent.rng.bit_generator.state,
        "agent": plain,
        "rules": rules,
        "arrays": sorted(arrays),
    }
    arrays["meta"] = np.asarray(json.dumps(meta))
    with open(path, "wb") as f:
        np.savez(f, allow_pickle=False, **arrays)


def load(cls: type[CoCreationAgent], path: str | os.PathLike[str]) -> CoCreationAgent:
    """Restore an agent written by :func:`save`.

    Args:
        cls: The agent class to build.
        path: The checkpoint file.

    Returns:
        A new agent in the saved state.

    Raises:
        FileNotFoundError: No such file.
        ValueError: The file is not a readable checkpoint, is corrupt, or was
            written in another checkpoint format.
    """
    where = repr(os.fspath(path))
    if not os.path.isfile(path):
        raise FileNotFoundError(f"no agent checkpoint at {where}")
    try:
        with np.load(path, allow_pickle=False) as data:
            arrays = {key: data[key] for key in data.files}
        meta = json.loads(str(arrays.pop("meta")))
        fmt = meta.get("format")
    except Exception as exc:
        raise ValueError(f"{where} is not a readable agent checkpoint: {exc}") from exc
    if fmt != FORMAT:
        raise ValueError(f"{where} has checkpoint format {fmt!r}; this version reads {FORMAT!r}")
    try:
        missing = sorted(set(meta["arrays"]) - set(arrays))
        if missing:
            raise ValueError(f"missing arrays {missing}")
        agent = cls(config_from_dict(meta["config"]))
        bit_gen = meta["rng"]
        agent.rng = np.random.Generator(getattr(np.random, bit_gen["bit_generator"])())
        agent.rng.bit_generator.state = bit_gen
        expected = set(vars(agent))
        _restore_plain(agent, meta["agent"], arrays, "agent/")
        if set(vars(agent)) != expected:
            raise ValueError(f"unknown attributes {sorted(set(vars(agent)) - expected)}")
        if len(meta["rules"]) != len(agent._rules):
            raise ValueError("the number of rule types does not match the config")
        for k, (rule, saved) in enumerate(zip(agent._rules, meta["rules"], strict=True)):
            prefix = f"rule{k}/"
            mem_state = _sub_state(arrays, prefix + "memory/")
            rule.memory = KernelMemory.from_state_dict(mem_state, rule.memory.config)
            rule.habit.load_state_dict(_sub_state(arrays, prefix + "habit/"))
            _restore_plain(rule, saved, arrays, prefix)
    except (KeyError, TypeError, ValueError, AttributeError, IndexError) as exc:
        raise ValueError(f"{where} is a corrupt agent checkpoint: {exc!r}") from exc
    return agent


def config_from_dict(d: dict[str, Any]) -> AgentConfig:
    """Rebuild an :class:`AgentConfig` from ``dataclasses.asdict`` output read from JSON.

    Raises:
        ValueError: It sets an option this version no longer has to a value
            that changed the behaviour.
    """

    def tuples(fields: dict[str, Any]) -> dict[str, Any]:
        return {k: tuple(v) if isinstance(v, list) else v for k, v in fields.items()}

    rules = tuple(RuleSpec(**tuples(r)) for r in d["rules"])
    memory = from_saved(tuples(_without_removed(d["memory"], _REMOVED_MEMORY, "memory.")))
    rest = {
        k: v for k, v in _without_removed(d, _REMOVED, "").items() if k not in ("rules", "memory")
    }
    return AgentConfig(**rest, rules=rules, memory=memory)


def _without_removed(
    d: dict[str, Any], removed: dict[str, tuple[Any, ...]], where: str
) -> dict[str, Any]:
    for key, same in removed.items():
        if key in d and d[key] not in same:
            raise ValueError(
                f"written with {where}{key} = {d[key]!r}, an option this version no longer has"
            )
    return {k: v for k, v in d.items() if k not in removed}

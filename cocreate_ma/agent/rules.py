"""Rule types: what each rule type of the agent looks at, and plain values checked by type.

A rule type names the observation fields of its context ``c`` and response
``r`` (:class:`RuleSpec`); :data:`RULES` holds the built-in ones by name.
:func:`conform` checks a plain value (from a scenario file) against a field's
type, for :meth:`RuleSpec.from_params` and
:meth:`~cocreate_ma.agent.config.AgentConfig.from_params`.
"""

from __future__ import annotations

import dataclasses
import types
import typing
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from typing import Any

from cocreate_ma.suggest import did_you_mean
from cocreate_ma.world.observation import FIELDS

__all__ = ["BALL_RULE", "PARTNER_RULE", "RULES", "RuleSpec", "choice", "conform"]

#: Rule-type targets: whose turn/stop events trigger an observation.
TARGETS = ("other", "ball")


def hint(name: str, valid: Iterable[str]) -> str:
    return did_you_mean(name, valid)


def choice(key: str, value: Any, valid: Iterable[str]) -> None:
    """Raise if ``value`` is not one of ``valid``, suggesting the nearest."""
    valid = tuple(valid)
    if value not in valid:
        nearest = hint(value, valid) if isinstance(value, str) else ""
        raise ValueError(f"{key} must be one of {', '.join(valid)}; got {value!r}{nearest}")


@dataclass(frozen=True)
class RuleSpec:
    """What one rule type looks at.

    Attributes:
        name: Short name, used in ``Decision.info`` keys.
        target: Whose turn/stop events trigger an observation: ``"other"`` (the
            other seat's hand) or ``"ball"``.
        context: Observation fields of the context ``c`` (see
            :data:`cocreate_ma.world.observation.FIELDS`).
        response: Observation fields of the response ``r``.
        response_low: Lower corner of the response box (the prior's support).
        response_high: Upper corner of the response box.
    """

    name: str
    target: str
    context: tuple[str, ...]
    response: tuple[str, ...]
    response_low: tuple[float, ...]
    response_high: tuple[float, ...]

    def __post_init__(self) -> None:
        where = f"rule {self.name!r}"
        if not (isinstance(self.name, str) and self.name):
            raise ValueError(f"rule name must be a non-empty string, got {self.name!r}")
        choice(f"{where}: target", self.target, TARGETS)
        for key in ("context", "response"):
            names = getattr(self, key)
            if not names:
                raise ValueError(f"{where}: {key} needs at least one observation field")
            for f in names:
                if f not in FIELDS:
                    raise ValueError(
                        f"{where}: {key}: unknown observation field {f!r}{hint(f, FIELDS)}"
                    )
        if not len(self.response_low) == len(self.response_high) == len(self.response):
            raise ValueError(
                f"{where}: response_low and response_high need one number per response field"
                f" ({len(self.response)})"
            )

    @classmethod
    def from_params(cls, value: Any, key: str = "rules[0]") -> RuleSpec:
        """A rule type from a name of :data:`RULES` or a table of its fields.

        Args:
            value: A :class:`RuleSpec`, a name such as ``"partner"``, or a mapping
                with every field (lists for the tuples).
            key: Where the value stands, for messages.

        Raises:
            ValueError: Unknown name or key, a missing field, or a value of the
                wrong type.
        """
        if isinstance(value, RuleSpec):
            return value
        if isinstance(value, str):
            if value not in RULES:
                raise ValueError(
                    f"{key}: unknown rule type {value!r}{hint(value, RULES)}"
                    f" (built in: {', '.join(RULES)}; or give a table of its fields)"
                )
            return RULES[value]
        if not isinstance(value, Mapping):
            raise ValueError(
                f"{key} must be a rule name or a table, got {type(value).__name__} {value!r}"
            )
        names = [f.name for f in dataclasses.fields(cls)]
        for k in value:
            if k not in names:
                raise ValueError(
                    f"{key}.{k}: unknown key{hint(k, names)} (valid: {', '.join(names)})"
                )
        missing = [n for n in names if n not in value]
        if missing:
            raise ValueError(f"{key}: missing {', '.join(missing)}")
        hints = typing.get_type_hints(cls)
        return cls(**{n: conform(f"{key}.{n}", value[n], hints[n]) for n in names})


PARTNER_RULE = RuleSpec(
    name="partner",
    target="other",
    context=(
        "own_reach",
        "own_height",
        "own_grasp",
        "other_reach",
        "other_height",
        "other_grasp",
    ),
    response=("other_reach", "other_height", "other_grasp"),
    response_low=(0.0, 0.0, 0.0),
    response_high=(1.0, 1.0, 1.0),
)
BALL_RULE = RuleSpec(
    name="ball",
    target="ball",
    context=(
        "own_reach",
        "own_height",
        "own_grasp",
        "ball_reach",
        "ball_height",
        "i_hold",
    ),
    response=("ball_reach", "ball_height", "i_hold"),
    # Heights above 2 (high tosses) fall outside the prior's box, which is fine.
    response_low=(-0.5, -0.2, 0.0),
    response_high=(2.5, 2.0, 1.0),
)
#: The built-in rule types by name.
RULES: dict[str, RuleSpec] = {r.name: r for r in (PARTNER_RULE, BALL_RULE)}


def conform(key: str, value: Any, annotation: Any) -> Any:
    """``value`` as the type ``annotation`` names (an int counts as a float).

    Raises:
        ValueError: It is not of that type, naming ``key``.
    """
    if typing.get_origin(annotation) in (typing.Union, types.UnionType):
        for option in typing.get_args(annotation):
            try:
                return conform(key, value, option)
            except ValueError:
                continue
    elif annotation is type(None):
        if value is None:
            return None
    elif typing.get_origin(annotation) is tuple:
        if isinstance(value, (list, tuple)):
            item = typing.get_args(annotation)[0]
            return tuple(conform(f"{key}[{i}]", v, item) for i, v in enumerate(value))
    elif annotation is float:
        if isinstance(value, (int, float)) and not isinstance(value, bool):
            return float(value)
    elif isinstance(value, annotation) and not (annotation is int and isinstance(value, bool)):
        return value
    raise ValueError(f"{key} must be {describe(annotation)}, got {type(value).__name__} {value!r}")


def describe(annotation: Any) -> str:
    """A type in words, for messages."""
    if typing.get_origin(annotation) in (typing.Union, types.UnionType):
        return " or ".join(describe(a) for a in typing.get_args(annotation))
    if typing.get_origin(annotation) is tuple:
        return f"a list ({describe(typing.get_args(annotation)[0])} each)"
    words = {
        float: "a number",
        int: "an integer",
        bool: "true or false",
        str: "a string",
    }
    return words.get(annotation, "none" if annotation is type(None) else str(annotation))

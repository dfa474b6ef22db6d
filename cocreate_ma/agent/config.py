"""The agent's configuration: rule types, settings, and the one way to compose them.

:meth:`AgentConfig.from_params` is the single composition point. It turns the
plain parameters of a scenario seat (``params = {...}`` in a TOML file, which
:func:`cocreate_ma.players.registry.build` passes on as keyword arguments) or of a Python
call ``CoCreationAgent(**params)`` into an :class:`AgentConfig`, in this order:

1. ``model`` (``"paper"``, the default, or ``"intent"``) sets the agent
   fields of :data:`MODELS`, and ``preset`` (``"fast"``, the default: γ = 3;
   ``"slow"``: γ = 1) those of :data:`PRESETS`;
2. ``memory`` names a memory variant of
   :data:`~cocreate_ma.agent.memory.config.MEMORY_VARIANTS` (default
   :data:`~cocreate_ma.agent.memory.config.DEFAULT_MEMORY`);
3. every other key is an :class:`AgentConfig` field or a
   :class:`~cocreate_ma.agent.density.MemoryConfig` field and overrides what
   the preset or the variant set; nothing else changes with it;
4. ``rules`` lists the rule types: a name of :data:`RULES` or a table of
   :class:`RuleSpec` fields.

Every key and every observation field is checked by name; an unknown one is a
one-line :class:`ValueError` naming it and the nearest valid name, as scenario
keys are (:mod:`cocreate_ma.scenario.spec` adds the file and the seat). A TOML seat
with its own rule types::

    [seats.seat_0]
    player = "cocreation_agent"
    params = { preset = "slow", rules = [
        "ball",
        { name = "hand", target = "other", context = ["own_reach", "other_reach"],
          response = ["other_reach"], response_low = [0.0], response_high = [1.0] },
    ] }
"""

from __future__ import annotations

import dataclasses
import math
import typing
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from typing import Any

from cocreate_ma.agent.density import MemoryConfig
from cocreate_ma.agent.indices import HABIT_FUNCTIONS
from cocreate_ma.agent.memory.config import DEFAULT_MEMORY, MEMORY_VARIANTS
from cocreate_ma.agent.rules import (
    BALL_RULE,
    PARTNER_RULE,
    RULES,
    RuleSpec,
    choice,
    conform,
    hint,
)

__all__ = [
    "BALL_RULE",
    "MODELS",
    "MOTIONS",
    "PARTNER_RULE",
    "PRESETS",
    "RULES",
    "AgentConfig",
    "RuleSpec",
]

#: How an action is carried out (see :class:`AgentConfig`).
MOTIONS = ("glide", "min_jerk", "jump")
#: Habituation presets: agent fields by preset name (paper: γ = 3 fast, γ = 1 slow).
PRESETS: dict[str, dict[str, Any]] = {"fast": {"gamma": 3.0}, "slow": {"gamma": 1.0}}

#: The agent's models: the fields each sets before the preset's.
#:
#: - ``"paper"``: the paper's model as reproduced here, frozen: the reference
#:   every extension is measured against.
#: - ``"intent"``: the paper's model with four additions drawn from its own
#:   text, each a field of its own that an ablation turns off
#:   (``docs/extension.md``): actions relative to the thing they aim at
#:   (``relative_actions``; "the rule definition should be revised to support
#:   intention", the discussion), a ball let go into the other's grip
#:   (``hand_over``; the same), untried actions trusted a little
#:   (``trust_prior_count``; phase 1, "the robot simply tries various
#:   actions"), and habituation regulated by the partner's excitement
#:   (``excitement_samples``; future work).
MODELS: dict[str, dict[str, Any]] = {
    "paper": {},
    "intent": {
        "relative_actions": True,
        "hand_over": True,
        "excitement_samples": 20.0,
        "trust_prior_count": 0.02,
    },
}


@dataclass(frozen=True)
class AgentConfig:
    """Parameters of the co-creation agent.

    Attributes:
        model: The name of the model the fields came from (:data:`MODELS`),
            kept for the record; the fields themselves decide the behaviour.
        gamma: Habituation step ``γ`` (paper: 3 fast, 1 slow).
        beta: Trust exponent ``β`` in ``trust = (count / N)^β``.
        habit_fn: ``"step"`` (the paper's), ``"linear"`` or ``"tanh"`` (see
            :data:`~cocreate_ma.agent.indices.HABIT_FUNCTIONS`).
        habituation: False for the never-habituating baseline.
        decision_interval_s: Seconds between decisions.
        observe_interval_s: Longest time between a rule type's observations.
        motion: ``"glide"`` (default): the commanded posture moves linearly to
            the chosen action over the decision interval, as the paper's
            action is "the posture one second after the robot begins to act";
            ``"jump"``: the action is commanded at once (the hand then gets
            there at the env's speed limit, in about half a second);
            ``"min_jerk"``: the same path as glide with a minimum-jerk time
            course (Flash & Hogan 1985), slow at both ends and 1.875 times the
            mean speed mid-move.
        habit_bandwidth_scale: The habit trace's context bandwidth as a multiple
            of the memories' (1: the same kernel; smaller: habituation stays
            closer to the context where a rule was confirmed).
        excitement_samples: 0 (default, the paper's model): habituation at
            the rate ``h`` gives. Positive: the named extension *excitement-
            regulated habituation* from the paper's future work ("if a partner
            is excited enough, the robot decelerates habituation and stays with
            current rules"): the partner's excitement ``e`` is a running mean,
            over about this many partner-rule observations, of whether the
            partner *answered*: the observation was triggered by the partner's
            own move (its hand turned or stopped, not the one-second timeout)
            and that response was the predicted one (surprise below the
            conditional entropy). Every habit increment is scaled by
            ``1 - e``. A partner who keeps answering as predicted holds the
            agent on the rule; one who stops moving (bored, or never engaged)
            or moves unpredictably lets it habituate and move on. At least 1.
        relative_actions: False (the paper's model): an action is the grid
            posture itself. True: the extension *actions relative to their
            aim*: each grid action is read in the frame of its anchor, the
            ball (or, with the ball in hand, the other's hand), and followed
            as the anchor moves (:func:`~cocreate_ma.agent.actions.relative_posture`),
            so one action means "take the ball" or "give it" wherever the
            ball and the hands are.
        hand_over: False (the paper's model): the hand's grasp is the
            action's. True: the extension *hand-over*: a hand that decided,
            holding the ball, an action held out and closed opens while the
            other's closed hand has hold of the ball
            (:func:`~cocreate_ma.players.frames.hands_over`), as a person
            handing a ball over lets go when it is gripped, so a give needs
            no second, timed decision to release.
        trust_prior_count: 0 (the paper's model): ``trust = (count / N)^β``.
            Positive: the extension *exploration beyond trust's domain*:
            every action carries this pseudo-count in trust
            (:func:`~cocreate_ma.agent.indices.trust_with_prior`), so an
            untried action is trusted like one tried that often until the
            memory fills; the paper's phase 1, in which "the robot simply
            tries various actions".
        rules: The rule types (names unique).
        memory: Memory settings shared by the rule types (dimensions and the
            response box come from each :class:`RuleSpec`); by default the
            ``DEFAULT_MEMORY`` variant of
            :data:`~cocreate_ma.agent.memory.config.MEMORY_VARIANTS`.
    """

    model: str = "paper"
    gamma: float = 3.0
    beta: float = 0.5
    habit_fn: str = "step"
    habituation: bool = True
    decision_interval_s: float = 1.0
    observe_interval_s: float = 1.0
    motion: str = "glide"
    habit_bandwidth_scale: float = 1.0
    excitement_samples: float = 0.0
    relative_actions: bool = False
    hand_over: bool = False
    trust_prior_count: float = 0.0
    rules: tuple[RuleSpec, ...] = (PARTNER_RULE, BALL_RULE)
    memory: MemoryConfig = field(default_factory=lambda: MEMORY_VARIANTS[DEFAULT_MEMORY])

    def __post_init__(self) -> None:
        choice("model", self.model, MODELS)
        choice("habit_fn", self.habit_fn, HABIT_FUNCTIONS)
        choice("motion", self.motion, MOTIONS)
        if self.gamma < 0 or self.beta < 0:
            raise ValueError("gamma and beta must be >= 0")
        if not (math.isfinite(self.habit_bandwidth_scale) and self.habit_bandwidth_scale > 0):
            raise ValueError("habit_bandwidth_scale must be finite and positive")
        n = self.excitement_samples
        if not (math.isfinite(n) and (n == 0 or n >= 1)):
            raise ValueError(f"excitement_samples must be 0 (off) or finite and >= 1, got {n}")
        k = self.trust_prior_count
        if not (math.isfinite(k) and k >= 0):
            raise ValueError(f"trust_prior_count must be finite and >= 0, got {k}")
        if self.decision_interval_s <= 0 or self.observe_interval_s <= 0:
            raise ValueError("decision_interval_s and observe_interval_s must be positive")
        if not self.rules:
            raise ValueError("rules: at least one rule type is needed")
        names = [r.name for r in self.rules]
        if len(set(names)) < len(names):
            raise ValueError(f"rules: names must be unique, got {names}")

    @classmethod
    def from_params(cls, params: Mapping[str, Any]) -> AgentConfig:
        """Compose a configuration from plain parameters (see the module doc).

        Args:
            params: ``preset``, ``memory`` (a variant name), ``rules``, and any
                field of :class:`AgentConfig` or of
                :class:`~cocreate_ma.agent.density.MemoryConfig` but the ones
                each rule sets (``context_dim``, ``response_dim``,
                ``response_low``, ``response_high``).

        Raises:
            ValueError: One line naming the key: unknown (with the nearest
                valid key), of the wrong type, or out of range.
        """
        for key in params:
            if key not in PARAMS:
                valid = ", ".join(sorted(PARAMS))
                raise ValueError(f"unknown parameter {key!r}{hint(key, PARAMS)} (valid: {valid})")
        model = params.get("model", "paper")
        choice("model", model, MODELS)
        preset = params.get("preset", "fast")
        choice("preset", preset, PRESETS)
        memory = params.get("memory", DEFAULT_MEMORY)
        if not isinstance(memory, MemoryConfig):
            choice("memory", memory, MEMORY_VARIANTS)
            memory = MEMORY_VARIANTS[memory]
        changes = {k: conform(k, params[k], t) for k, t in _MEMORY_FIELDS.items() if k in params}
        agent = MODELS[model] | PRESETS[preset] | {"model": model}
        agent |= {k: conform(k, params[k], t) for k, t in _AGENT_FIELDS.items() if k in params}
        if "rules" in params:
            rules = params["rules"]
            if isinstance(rules, (str, Mapping)) or not isinstance(rules, Iterable):
                raise ValueError(f"rules must be a list, got {type(rules).__name__} {rules!r}")
            agent["rules"] = tuple(
                RuleSpec.from_params(r, f"rules[{i}]") for i, r in enumerate(rules)
            )
        # Named, the other variant's setting would be an error or (pooled) dropped.
        other = [k for k in _OTHER_VARIANT[memory.variant] if params.get(k)]
        if other:
            wanted = "joint" if memory.variant == "pooled" else "pooled"
            raise ValueError(
                f"{other[0]} applies to the {wanted} memory only; this agent's memory is the"
                f' {memory.variant} variant: use memory = "{wanted}" or drop it'
            )
        return cls(**agent, memory=dataclasses.replace(memory, **changes))

    def memory_config(self, rule: RuleSpec) -> MemoryConfig:
        """The memory settings of one rule type."""
        return dataclasses.replace(
            self.memory,
            context_dim=len(rule.context),
            response_dim=len(rule.response),
            response_low=rule.response_low,
            response_high=rule.response_high,
        )


#: MemoryConfig fields each rule type sets from its RuleSpec.
_PER_RULE = {"context_dim", "response_dim", "response_low", "response_high"}
#: Per memory variant, the settings of the other one.
_OTHER_VARIANT = {
    "joint": ("density_action_bandwidth", "pool_info"),
    "pooled": ("action_bandwidth",),
}
_AGENT_FIELDS = {
    k: t for k, t in typing.get_type_hints(AgentConfig).items() if k not in ("rules", "memory")
}
_MEMORY_FIELDS = {
    # ``memory`` names the variant.
    k: t
    for k, t in typing.get_type_hints(MemoryConfig).items()
    if k not in {*_PER_RULE, "variant"}
}
#: Every key :meth:`AgentConfig.from_params` accepts.
PARAMS = frozenset({"preset", "memory", "rules", *_AGENT_FIELDS, *_MEMORY_FIELDS})

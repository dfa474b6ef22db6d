"""The co-creation agent: response prediction and habituation (paper section III).

Description:
    For each rule type (by default the partner's response and the ball's
    response) the agent keeps a :class:`~cocreate_ma.agent.density.KernelMemory`
    of (c, a, r) samples and a :class:`~cocreate_ma.agent.indices.HabitTrace`.
    Once a second it picks ``argmax_a Σ_k ruled_k(c, a) · exp(-habit_k(c, a))``
    over the 125 grid postures; it then holds that target posture.

Observation timing (paper IV.A):
    A rule type *observes* when its target (the other seat's hand, or the
    ball) turns or stops, and at the latest ``observe_interval_s`` after its
    previous observation. An observation scores the response against the
    memory (surprise, entropy), updates the habit at the context and action of
    the current decision, and only then adds the sample.

Context and response (DESIGN open point 4):
    Each :class:`RuleSpec` names observation fields (see
    :mod:`cocreate_ma.observation`) for ``c`` and ``r``; since observations are
    ego-centric, one spec serves either seat. Defaults: the partner rule sees
    both postures and predicts the other's posture; the ball rule sees the own
    posture, the ball's position and whether it holds the ball, and predicts
    the ball's position and whether it holds it.

Exploration (DESIGN open point 3):
    Comes from the memory's broad prior pseudo-observation: an untried (c, a)
    has a broad conditional, hence a large I (the paper's over-estimation),
    tempered by ``trust = (count / N)^β``.

Arguments:
    config: An :class:`AgentConfig`; or build one with ``preset`` ("fast":
    γ = 3, "slow": γ = 1) and keyword overrides.

Version history:
    0.1: first version.
"""

from __future__ import annotations

import dataclasses
import math
import os
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from cocreate_ma.agent import checkpoint
from cocreate_ma.agent.actions import N_ACTIONS, action_grid
from cocreate_ma.agent.density import KernelMemory, MemoryConfig
from cocreate_ma.agent.indices import (
    HABIT_FUNCTIONS,
    HabitTrace,
    act,
    delta_habit,
    motiv,
    ruled,
    trust,
)
from cocreate_ma.interfaces import Decision, Step
from cocreate_ma.observation import FIELDS, INDEX, OWN_POSTURE

__all__ = [
    "BALL_RULE",
    "MOTIONS",
    "PARTNER_RULE",
    "AgentConfig",
    "CoCreationAgent",
    "RuleSpec",
    "motion_path",
]

#: How an action is carried out (see :class:`AgentConfig`).
MOTIONS = ("glide", "min_jerk", "jump")


@dataclass(frozen=True)
class RuleSpec:
    """What one rule type looks at.

    Attributes:
        name: Short name, used in ``Decision.info`` keys.
        target: Whose turn/stop events trigger an observation: ``"other"`` (the
            other seat's hand) or ``"ball"``.
        context: Observation fields of the context ``c``.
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
        if self.target not in ("other", "ball"):
            raise ValueError(f"rule {self.name!r}: target must be 'other' or 'ball'")
        for f in (*self.context, *self.response):
            if f not in INDEX:
                raise ValueError(f"rule {self.name!r}: unknown observation field {f!r}")
        if not len(self.response_low) == len(self.response_high) == len(self.response):
            raise ValueError(f"rule {self.name!r}: response box must match the response fields")


def motion_path(motion: str, start: np.ndarray, action: np.ndarray, frac: float) -> np.ndarray:
    """The posture commanded ``frac`` of a decision interval after deciding ``action``.

    Args:
        motion: One of :data:`MOTIONS` (see :class:`AgentConfig`).
        start: (3,) posture at the decision.
        action: (3,) the chosen action's posture.
        frac: Elapsed share of the interval, in [0, 1].
    """
    start, action = np.asarray(start, dtype=float), np.asarray(action, dtype=float)
    if motion == "jump":
        return action.copy()
    if motion == "min_jerk":
        # Flash & Hogan's minimum-jerk profile: bell-shaped speed, peak
        # 1.875 times the mean at mid-move, as in human reaching.
        frac = frac**3 * (10.0 - 15.0 * frac + 6.0 * frac**2)
    out: np.ndarray = start + frac * (action - start)
    return out


PARTNER_RULE = RuleSpec(
    name="partner",
    target="other",
    context=("own_reach", "own_height", "own_grasp", "other_reach", "other_height", "other_grasp"),
    response=("other_reach", "other_height", "other_grasp"),
    response_low=(0.0, 0.0, 0.0),
    response_high=(1.0, 1.0, 1.0),
)
BALL_RULE = RuleSpec(
    name="ball",
    target="ball",
    context=("own_reach", "own_height", "own_grasp", "ball_reach", "ball_height", "i_hold"),
    response=("ball_reach", "ball_height", "i_hold"),
    # Heights above 2 (high tosses) fall outside the prior's box, which is fine.
    response_low=(-0.5, -0.2, 0.0),
    response_high=(2.5, 2.0, 1.0),
)


@dataclass(frozen=True)
class AgentConfig:
    """Parameters of the co-creation agent.

    Attributes:
        gamma: Habituation step ``γ`` (paper: 3 fast, 1 slow).
        beta: Trust exponent ``β`` in ``trust = (count / N)^β``.
        habit_fn: ``"step"`` (the paper's), ``"linear"`` or ``"tanh"``.
        habituation: False for the never-habituating baseline.
        habit_bandwidth_scale: The habit trace's context bandwidth as a multiple
            of the memories' (1: the same kernel; smaller: habituation stays
            closer to the context where a rule was confirmed). Measured (fast,
            seeds 0-19, reciprocated passing / drop-take / feint /
            complementary / rolling of 20): 1 gives 10 / 10 / 1 / 0 / 0; 0.5
            gives 5 / 6 / 4 / 1 / 0; 0.25 gives 4 / 8 / 1 / 0 / 0; 2 gives 7 / 8
            / 2 / 3 / 0.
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
        decision_interval_s: Seconds between decisions.
        motion: ``"glide"`` (default): the commanded posture moves linearly to
            the chosen action over the decision interval, as the paper's
            action is "the posture one second after the robot begins to act";
            ``"jump"``: the action is commanded at once (the hand then gets
            there at the env's speed limit, in about half a second);
            ``"min_jerk"``: the same path with a minimum-jerk time course
            (Flash & Hogan 1985), slow at both ends and 1.875 times the mean
            speed mid-move.
            Measured (fast, seeds 0-99, reciprocated passing / drop-take / feint
            / complementary / rolling of 100): glide 37 / 41 / 12 / 8 / 0,
            min_jerk 38 / 41 / 8 / 9 / 1, jump 11 / 11 / 8 / 9 / 1.
        observe_interval_s: Longest time between a rule type's observations.
        rules: The rule types.
        memory: Memory settings shared by the rule types (dimensions and the
            response box come from each :class:`RuleSpec`).
    """

    gamma: float = 3.0
    beta: float = 0.5
    habit_fn: str = "step"
    habituation: bool = True
    decision_interval_s: float = 1.0
    observe_interval_s: float = 1.0
    motion: str = "glide"
    habit_bandwidth_scale: float = 1.0
    excitement_samples: float = 0.0
    rules: tuple[RuleSpec, ...] = (PARTNER_RULE, BALL_RULE)
    # The pooled memory: exact action match in the conditional, the action
    # kernel on p(c, a) alone and I pooled over it (see the density module doc).
    memory: MemoryConfig = field(
        default_factory=lambda: MemoryConfig(
            action_bandwidth=0.0, density_action_bandwidth=0.1, pool_info=True
        )
    )

    def __post_init__(self) -> None:
        if self.habit_fn not in HABIT_FUNCTIONS:
            raise ValueError(f"habit_fn must be one of {sorted(HABIT_FUNCTIONS)}")
        if self.gamma < 0 or self.beta < 0:
            raise ValueError("gamma and beta must be >= 0")
        if self.motion not in MOTIONS:
            raise ValueError(f"motion must be one of {', '.join(MOTIONS)}; got {self.motion!r}")
        if not (math.isfinite(self.habit_bandwidth_scale) and self.habit_bandwidth_scale > 0):
            raise ValueError("habit_bandwidth_scale must be finite and positive")
        n = self.excitement_samples
        if not (math.isfinite(n) and (n == 0 or n >= 1)):
            raise ValueError(f"excitement_samples must be 0 (off) or finite and >= 1, got {n}")
        if self.decision_interval_s <= 0 or self.observe_interval_s <= 0:
            raise ValueError("intervals must be positive")
        if not self.rules:
            raise ValueError("at least one rule type is needed")

    @classmethod
    def preset(cls, name: str, **overrides: Any) -> AgentConfig:
        """Return the ``"fast"`` (γ = 3) or ``"slow"`` (γ = 1) habituation preset."""
        presets = {"fast": {"gamma": 3.0}, "slow": {"gamma": 1.0}}
        if name not in presets:
            raise ValueError(f"unknown preset {name!r}; choose from {sorted(presets)}")
        return cls(**{**presets[name], **overrides})

    def memory_config(self, rule: RuleSpec) -> MemoryConfig:
        """The memory settings of one rule type."""
        return dataclasses.replace(
            self.memory,
            context_dim=len(rule.context),
            response_dim=len(rule.response),
            response_low=rule.response_low,
            response_high=rule.response_high,
        )


#: The per-action values of :meth:`CoCreationAgent.snapshot`, per rule type:
#: I (nats), trust, ruled = I * trust, habit, motiv = ruled * exp(-habit).
SNAPSHOT_KEYS = ("info", "trust", "ruled", "habit", "motiv")


class _Rule:
    """One rule type's memory, habit trace and bookkeeping."""

    def __init__(self, spec: RuleSpec, config: AgentConfig) -> None:
        self.spec = spec
        self.ctx_idx = np.array([INDEX[f] for f in spec.context])
        self.resp_idx = np.array([INDEX[f] for f in spec.response])
        self.memory = KernelMemory(config.memory_config(spec))
        scale = config.habit_bandwidth_scale
        self.habit = HabitTrace(len(spec.context), scale * self.memory.bandwidths[0])
        self.context = np.zeros(len(spec.context))
        self.last_obs_s = 0.0
        self.info: dict[str, float] = {}


class CoCreationAgent:
    """The paper's robot model as a :class:`~cocreate_ma.interfaces.Player`.

    Args:
        config: Full configuration; if given, ``preset`` and the overrides from
            ``gamma`` to ``motion`` (the :class:`AgentConfig` fields) must be
            unset, while the memory overrides below still apply to it.
        preset: ``"fast"`` (γ = 3) or ``"slow"`` (γ = 1).
        gamma: Override of the habituation step.
        beta: Override of the trust exponent.
        habit_fn: Override of the habit function (``"step"``, ``"linear"``, ``"tanh"``).
        habituation: False for the never-habituating baseline.
        prior_weight: Override of the memories' prior weight.
        action_bandwidth: Override of the action kernel bandwidth of the memories'
            conditional and density alike (default 0.1, the dense path, at most
            4000 samples; 0: exact match everywhere).
        density_action_bandwidth: An action kernel on the density p(c, a) alone,
            with an exact-match conditional (``action_bandwidth`` then defaults
            to 0): the fast variant, 20-75x cheaper per decision at N = 1000-4000.
            Without ``config``, an exact-match conditional (this, or
            ``action_bandwidth=0``) also gets :class:`MemoryConfig`'s default
            capacity (20 000 samples) instead of the dense path's 4000.
        pool_info: With ``density_action_bandwidth``, pool each action's I over
            its neighbours under that kernel (the recommended fast variant:
            ``CoCreationAgent(density_action_bandwidth=0.1, pool_info=True)``).
        estimator: Override of the memories' I estimator.
        motion: Override of how an action is carried out (one of :data:`MOTIONS`).
        habit_bandwidth_scale: Override of the habit trace's context bandwidth,
            as a multiple of the memories'.
        excitement_samples: Override: excitement-regulated habituation (see
            :class:`AgentConfig`; 0 is the paper's model).
    """

    def __init__(
        self,
        config: AgentConfig | None = None,
        *,
        preset: str = "fast",
        gamma: float | None = None,
        beta: float | None = None,
        habit_fn: str | None = None,
        habituation: bool | None = None,
        prior_weight: float | None = None,
        action_bandwidth: float | None = None,
        density_action_bandwidth: float | None = None,
        pool_info: bool | None = None,
        estimator: str | None = None,
        motion: str | None = None,
        habit_bandwidth_scale: float | None = None,
        excitement_samples: float | None = None,
    ) -> None:
        overrides = _given(
            gamma=gamma,
            beta=beta,
            habit_fn=habit_fn,
            habituation=habituation,
            motion=motion,
            habit_bandwidth_scale=habit_bandwidth_scale,
            excitement_samples=excitement_samples,
        )
        given_config = config is not None
        if config is None:
            config = AgentConfig.preset(preset, **overrides)
        elif overrides:
            raise ValueError("pass either a config or keyword overrides, not both")
        memory = _given(
            prior_weight=prior_weight,
            action_bandwidth=action_bandwidth,
            density_action_bandwidth=density_action_bandwidth,
            pool_info=pool_info,
            estimator=estimator,
        )
        if density_action_bandwidth is not None:
            # The kernel on p(c, a) alone needs an exact-match conditional.
            memory.setdefault("action_bandwidth", 0.0)
        if not given_config and memory.get("action_bandwidth", config.memory.action_bandwidth) == 0:
            # The preset's 4000 is the dense path's limit; exact matching holds more.
            memory["capacity"] = MemoryConfig().capacity
        if memory:
            config = dataclasses.replace(
                config, memory=dataclasses.replace(config.memory, **memory)
            )
        self.config = config
        keys = ("info", "trust", "ruled", "habit", "ess", "surprise", "pred_error")
        per_rule = [f"{key}_{r.name}" for r in config.rules for key in keys]
        extra = ("excitement",) if config.excitement_samples > 0 else ()
        self.info_fields: tuple[str, ...] = (
            "decided",
            "action_index",
            "motiv",
            *per_rule,
            *extra,
        )
        self._h = HABIT_FUNCTIONS[config.habit_fn](config.gamma)
        self._grid = action_grid()
        self.reset(None)

    def reset(self, seed: int | np.random.SeedSequence | None = None) -> None:
        """Forget everything; seed the tie-breaking generator."""
        self.rng = np.random.default_rng(seed)
        self._rules = [_Rule(spec, self.config) for spec in self.config.rules]
        self.t_s = 0.0
        self._next_decision_s = 0.0
        self._action = -1
        self._target = np.array([0.3, 0.5, 0.2])
        self._start = self._target.copy()
        self._decided_s = 0.0
        self._dt_s = 0.05
        self._decision_info: dict[str, float] = {}
        self.action_history: list[int] = []
        self.excitement = 0.0
        # The latest decision's values of every action (see :meth:`snapshot`).
        self._values = np.full((len(self._rules), len(SNAPSHOT_KEYS), N_ACTIONS), np.nan)

    # ------------------------------------------------------------------ acting

    def act(self, observation: np.ndarray) -> Decision:
        """Decide a new target posture once per ``decision_interval_s``; else move toward it.

        With ``motion="glide"`` (the paper's "posture at one second after the
        robot begins to act") the commanded posture moves linearly from where
        the hand was at the decision to the chosen action over the interval;
        ``"min_jerk"`` follows the same path with a minimum-jerk time course,
        and ``"jump"`` commands the action at once.
        """
        decided = self.t_s >= self._next_decision_s - 1e-9
        if decided:
            self._start = np.asarray(observation, dtype=float)[OWN_POSTURE].copy()
            self._decided_s = self.t_s
            self._decide(np.asarray(observation, dtype=float))
            self._next_decision_s += self.config.decision_interval_s
        info = dict(self._decision_info)
        for rule in self._rules:
            info.update(rule.info)
        info["decided"] = float(decided)
        if self.config.excitement_samples > 0:
            info["excitement"] = self.excitement
        frac = min(1.0, (self.t_s - self._decided_s + self._dt_s) / self.config.decision_interval_s)
        target = motion_path(self.config.motion, self._start, self._target, frac)
        return Decision(np.clip(target, 0.0, 1.0), info)

    def _decide(self, observation: np.ndarray) -> None:
        motivs, parts = [], {}
        for rule in self._rules:
            rule.context = observation[rule.ctx_idx].copy()
            stats = rule.memory.evaluate(rule.context)
            tr = trust(stats.log_count, stats.n_total, self.config.beta)
            ru = ruled(stats.info, tr)
            h_c = self.config.habit_bandwidth_scale * rule.memory.bandwidths[0]
            if not np.array_equal(h_c, rule.habit.bandwidth):
                rule.habit.set_bandwidth(h_c)
            habit = rule.habit.habit(rule.context)
            motivs.append(motiv(ru, habit))
            parts[rule.spec.name] = (stats.info, tr, ru, habit, stats.ess)
        self._action = act(motivs, self.rng)
        self._target = self._grid[self._action].copy()
        self.action_history.append(self._action)
        a = self._action
        info = {"action_index": float(a), "motiv": _finite(sum(m[a] for m in motivs))}
        for name, (i_, tr, ru, habit, ess) in parts.items():
            info |= {
                f"info_{name}": _finite(i_[a]),
                f"trust_{name}": _finite(tr[a]),
                f"ruled_{name}": _finite(ru[a]),
                f"habit_{name}": _finite(habit[a]),
                f"ess_{name}": _finite(ess[a]),
            }
        self._decision_info = info
        # Copied now: the memories may reuse their buffers when they learn.
        self._values = np.array(
            [[*parts[r.spec.name][:4], m] for r, m in zip(self._rules, motivs, strict=True)],
            dtype=float,
        )

    # ------------------------------------------------------------------ observing

    def observe(self, step: Step) -> None:
        """Score, habituate and remember the rule types whose target turned or stopped."""
        if step.t_s > self.t_s:
            self._dt_s = step.t_s - self.t_s
        self.t_s = step.t_s
        if self._action < 0:
            return
        other = f"seat_{1 - step.seat}"
        subjects = {e.subject for e in step.events if e.kind in ("turn", "stop")}
        observation = np.asarray(step.observation, dtype=float)
        for rule in self._rules:
            target = other if rule.spec.target == "other" else "ball"
            due = step.t_s - rule.last_obs_s >= self.config.observe_interval_s - 1e-9
            if target in subjects or due:
                self._learn(rule, observation[rule.resp_idx], moved=target in subjects)
                rule.last_obs_s = step.t_s

    def _learn(self, rule: _Rule, response: np.ndarray, moved: bool) -> None:
        c, a, mem = rule.context, self._action, rule.memory
        surprise = mem.surprise(c, a, response)
        _, entropy, _ = mem.evaluate_action(c, a)
        n_excite = self.config.excitement_samples
        if self.config.habituation:
            delta = float(delta_habit(np.array([entropy]), np.array([surprise]), self._h)[0])
            if n_excite > 0:
                delta *= 1.0 - self.excitement
            rule.habit.add(c, a, delta)
        if n_excite > 0 and rule.spec.target == "other" and math.isfinite(surprise - entropy):
            answered = float(moved and surprise < entropy)
            self.excitement += (answered - self.excitement) / n_excite
        mem.add(c, a, response)
        name = rule.spec.name
        rule.info = {
            f"surprise_{name}": _finite(surprise),
            f"pred_error_{name}": _finite(surprise - entropy),
        }

    # ------------------------------------------------------------------ measures

    def distinct_actions(self) -> int:
        """Number of different actions tried so far."""
        return len(set(self.action_history))

    def action_entropy(self, last: int | None = None) -> float:
        """Entropy (nats) of the action distribution, over the ``last`` decisions or all."""
        from cocreate_ma.measures import action_entropy

        hist = self.action_history[-last:] if last else self.action_history
        return action_entropy(hist, unit="nats")

    def snapshot(self) -> dict[str, np.ndarray] | None:
        """Every action's values at the latest decision, or None before the first.

        Returns:
            ``decision`` (how many decisions so far, 0-d), ``t_s`` (when it
            was taken, 0-d), ``action`` (the chosen index, 0-d), and for each
            key of :data:`SNAPSHOT_KEYS` and rule type ``name`` an array
            ``{key}_{name}`` of the 125 actions' values, in action-index order.
            Reading a snapshot changes nothing in the agent.
        """
        if not self.action_history:
            return None
        out = {
            "decision": np.asarray(len(self.action_history)),
            "t_s": np.asarray(self._decided_s),
            "action": np.asarray(self._action),
        }
        for rule, values in zip(self._rules, self._values, strict=True):
            for key, row in zip(SNAPSHOT_KEYS, values, strict=True):
                out[f"{key}_{rule.spec.name}"] = row.copy()
        return out

    # ------------------------------------------------------------------ checkpoint

    def save(self, path: str | os.PathLike[str]) -> None:
        """Write the agent's whole state to one ``.npz`` file (see :mod:`.checkpoint`).

        Raises:
            TypeError: Some attribute cannot be stored without pickling.
        """
        checkpoint.save(self, path)

    @classmethod
    def load(cls, path: str | os.PathLike[str]) -> CoCreationAgent:
        """Restore an agent written by :meth:`save`; it continues exactly as the saved one.

        Raises:
            FileNotFoundError: No such file.
            ValueError: The file is not a readable checkpoint, is corrupt, or was
                written in another checkpoint format.
        """
        return checkpoint.load(cls, path)


def _given(**values: Any) -> dict[str, Any]:
    """The keyword arguments that were given (not None)."""
    return {k: v for k, v in values.items() if v is not None}


def _finite(x: float | np.floating[Any]) -> float:
    """A JSON-safe float (NaN and infinities become 0 / ±1e300)."""
    v = float(x)
    if math.isnan(v):
        return 0.0
    return max(min(v, 1e300), -1e300)


# Fields must stay in the observation layout this module was written against.
assert {"own_reach", "other_reach", "ball_reach", "i_hold"} <= set(FIELDS)

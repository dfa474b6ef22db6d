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

Context and response:
    Each :class:`RuleSpec` names observation fields (see
    :mod:`cocreate_ma.world.observation`) for ``c`` and ``r``; since observations are
    ego-centric, one spec serves either seat. Defaults: the partner rule sees
    both postures and predicts the other's posture; the ball rule sees the own
    posture, the ball's position and whether it holds the ball, and predicts
    the ball's position and whether it holds it.

Exploration:
    Comes from the memory's broad prior pseudo-observation: an untried (c, a)
    has a broad conditional, hence a large I (the paper's over-estimation),
    tempered by ``trust = (count / N)^β``.

Arguments:
    config: An :class:`AgentConfig`; or plain parameters that
    :meth:`AgentConfig.from_params` composes into one (``preset`` "fast":
    γ = 3, "slow": γ = 1; see :mod:`cocreate_ma.agent.config`).

Version history:
    0.1: first version.
"""

from __future__ import annotations

import inspect
import math
import os
from typing import Any

import numpy as np

from cocreate_ma.agent import checkpoint
from cocreate_ma.agent.actions import N_ACTIONS, action_grid, anchor, relative_posture
from cocreate_ma.agent.config import (
    BALL_RULE,
    MOTIONS,
    PARAMS,
    PARTNER_RULE,
    AgentConfig,
    RuleSpec,
)
from cocreate_ma.agent.density import KernelMemory
from cocreate_ma.agent.indices import (
    HABIT_FUNCTIONS,
    HabitTrace,
    act,
    delta_habit,
    motiv,
    ruled,
    trust,
    trust_with_prior,
)
from cocreate_ma.players.contracts import Decision, Step
from cocreate_ma.players.frames import LET_GO_GRASP, hands_over
from cocreate_ma.world.config import WorldConfig
from cocreate_ma.world.observation import DEFAULT_GEOMETRY, FIELDS, INDEX, OWN_POSTURE, Geometry

__all__ = [
    "BALL_RULE",
    "MOTIONS",
    "PARTNER_RULE",
    "AgentConfig",
    "CoCreationAgent",
    "RuleSpec",
    "motion_path",
]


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
        frac = frac * frac * frac * (10.0 - 15.0 * frac + 6.0 * frac * frac)
    out: np.ndarray = start + frac * (action - start)
    return out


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
    """The paper's robot model as a :class:`~cocreate_ma.players.contracts.Player`.

    Args:
        config: The whole configuration; or None to compose one from ``params``.
        **params: Plain parameters for :meth:`AgentConfig.from_params`
            (``preset``, ``memory``, ``rules`` and the fields of
            :class:`AgentConfig` and
            :class:`~cocreate_ma.agent.density.MemoryConfig`), as a scenario
            seat gives them; only without ``config``.

    Raises:
        ValueError: A parameter is unknown or invalid, or both ``config`` and
            ``params`` are given.
        TypeError: ``config`` is not an :class:`AgentConfig`.
    """

    def __init__(self, config: AgentConfig | None = None, **params: Any) -> None:
        if config is None:
            config = AgentConfig.from_params(params)
        elif params:
            raise ValueError(
                f"pass either a config or parameters, not both (got {', '.join(params)})"
            )
        elif not isinstance(config, AgentConfig):
            raise TypeError(
                f"config must be an AgentConfig, got {type(config).__name__} {config!r}"
                " (a scenario gives its fields as parameters)"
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
        self.grip_reach = DEFAULT_GEOMETRY.grip_reach
        self.reset(None)

    def use_world(self, config: WorldConfig) -> None:
        """Take the world's grip distance (relative actions aim with it)."""
        self.grip_reach = Geometry.of(config).grip_reach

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
        self._holding = False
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
        obs = np.asarray(observation, dtype=float)
        decided = self.t_s >= self._next_decision_s - 1e-9
        if decided:
            self._start = obs[OWN_POSTURE].copy()
            self._holding = bool(obs[INDEX["i_hold"]] > 0.5)
            self._decided_s = self.t_s
            self._decide(obs)
            self._next_decision_s += self.config.decision_interval_s
        info = dict(self._decision_info)
        for rule in self._rules:
            info.update(rule.info)
        info["decided"] = float(decided)
        if self.config.excitement_samples > 0:
            info["excitement"] = self.excitement
        if self.config.relative_actions and self._action >= 0:
            # The aim is followed as it moves: the ball rolls, the hand comes.
            at = anchor(obs, self.grip_reach, self._holding)
            self._target = relative_posture(self._grid[self._action], at)
        frac = min(1.0, (self.t_s - self._decided_s + self._dt_s) / self.config.decision_interval_s)
        # The method, not np.clip: the same ufunc without the dispatch (3 µs a step).
        target = motion_path(self.config.motion, self._start, self._target, frac).clip(0.0, 1.0)
        a = self._action
        if self.config.hand_over and a >= 0 and hands_over(self._grid[a], self._holding, obs):
            target[2] = LET_GO_GRASP
        return Decision(target, info)

    def _decide(self, observation: np.ndarray) -> None:
        motivs, parts = [], {}
        for rule in self._rules:
            rule.context = observation[rule.ctx_idx].copy()
            stats = rule.memory.evaluate(rule.context)
            kappa = self.config.trust_prior_count
            if kappa > 0:
                tr = trust_with_prior(stats.log_count, stats.n_total, self.config.beta, kappa)
            else:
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
        from cocreate_ma.record.measures import action_entropy

        hist = self.action_history[-last:] if last else self.action_history
        return action_entropy(hist, unit="nats")

    @property
    def decision_count(self) -> int:
        """How many decisions so far: the ``decision`` of the next :meth:`snapshot` (cheap)."""
        return len(self.action_history)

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


def _finite(x: float | np.floating[Any]) -> float:
    """A JSON-safe float (NaN and infinities become 0 / ±1e300)."""
    v = float(x)
    if math.isnan(v):
        return 0.0
    return max(min(v, 1e300), -1e300)


# The parameters by name, so that a scenario's keys are checked when the file
# is read (cocreate_ma.players.registry reads the signature), not only when the seat is built.
setattr(  # noqa: B010 (mypy refuses a plain assignment to a function attribute)
    CoCreationAgent.__init__,
    "__signature__",
    inspect.Signature(
        [
            inspect.Parameter("self", inspect.Parameter.POSITIONAL_OR_KEYWORD),
            inspect.Parameter("config", inspect.Parameter.POSITIONAL_OR_KEYWORD, default=None),
            *(
                inspect.Parameter(name, inspect.Parameter.KEYWORD_ONLY, default=None)
                for name in sorted(PARAMS)
            ),
        ]
    ),
)

# Fields must stay in the observation layout this module was written against.
assert {"own_reach", "other_reach", "ball_reach", "i_hold"} <= set(FIELDS)

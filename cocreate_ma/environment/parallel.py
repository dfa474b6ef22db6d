"""The two-seat PettingZoo environment over the ball world."""

from __future__ import annotations

import math
import weakref
from collections.abc import Callable, Mapping
from typing import TYPE_CHECKING, Any

import numpy as np
from gymnasium import spaces
from pettingzoo import ParallelEnv

from cocreate_ma import ENV_ID
from cocreate_ma.environment.actions import target_of
from cocreate_ma.environment.rewards import ResettableReward
from cocreate_ma.world import observation as obs_layout
from cocreate_ma.world.config import MAX_SUBSTEPS, world_preset
from cocreate_ma.world.events import Event, EventConfig, EventDetector
from cocreate_ma.world.physics import World, WorldConfig
from cocreate_ma.world.state import WorldState

if TYPE_CHECKING:
    from cocreate_ma.environment.display import Display

AGENTS = ("seat_0", "seat_1")
_SEAT = {agent: seat for seat, agent in enumerate(AGENTS)}
#: ``reward_fn(state, events) -> {agent: reward}`` (see :mod:`cocreate_ma.environment.rewards`).
RewardFn = Callable[[WorldState, tuple[Event, ...]], Mapping[str, float]]
BALL_STARTS = ("seat_0", "seat_1", "middle", "random")


class CoCreationEnv(ParallelEnv[str, np.ndarray, np.ndarray]):  # type: ignore[misc]
    """Two players and a ball in the sagittal plane.

    ## Description
    Two seats face each other across a floor: ``seat_0`` on the left,
    ``seat_1`` on the right, each with one hand; there is one ball. Hands move
    in x-z, grasp the ball when closed and touching it, and release it with
    their velocity, so the ball can be handed over, dropped, rolled or tossed
    (see :mod:`cocreate_ma.world.physics`). There is no task and no reward: what the
    players do with the ball is theirs to make up.

    ## Action space
    ``Box(0, 1, (3,), float32)`` per seat: the target posture ``(reach,
    height, grasp)``, ego-centric (reach 0 at the seat's own body, 1 fully
    extended toward the other seat; grasp > 0.5 closes the hand). The hand
    approaches the target with a speed limit (full range within one second).
    Values outside the box are clipped to it; NaN or infinite values, a wrong
    shape or an unknown agent raise ``ValueError``, and then no seat's target
    has changed (every action is checked before any is applied; the AEC form,
    :class:`~cocreate_ma.environment.aec.CheckedAEC`, raises on the step that
    receives the action). A seat missing from the action dict keeps its
    previous target.

    ## Observation space
    ``Box(float32, (17,))`` per seat, ego-centric and mirrored for
    ``seat_1``; see :mod:`cocreate_ma.world.observation` for the fields (own and
    other posture and velocity, ball position and velocity, who holds the
    ball). Values are clipped to the bounds.

    ## State
    ``state()`` returns the global state for centralised critics: a
    ``float32`` vector in ``state_space`` (a ``Box`` of 33), in one world frame
    for both seats (x in metres, seat 0 at negative x): the share of the
    episode gone, each seat's posture, rates, hand position and velocity and
    current target, the ball's position, velocity and spin, who holds it and
    whether it lies on the floor. :data:`cocreate_ma.world.observation.STATE_FIELDS`
    names the entries.

    ## Rewards, termination, truncation
    Rewards are 0 unless ``reward_fn`` is given: then each step's rewards are
    ``reward_fn(state, events)`` (the :class:`~cocreate_ma.world.state.WorldState`
    and the step's events), a mapping from agent to a finite number, 0 for
    an agent it leaves out; a ``reset()`` method of it is called on every
    reset (see :mod:`cocreate_ma.environment.rewards`, e.g. ``ReciprocatedPass``).
    Episodes never terminate; they are truncated after ``duration_s``
    simulated seconds (or ``max_cycles`` control steps).

    ## Infos
    Each seat's info holds ``"t_s"`` (simulated time), ``"state"`` (the raw
    physics state, a :class:`~cocreate_ma.world.state.WorldState`; ``.as_dict()``
    gives plain numbers), and ``"events"`` (a tuple of the
    step's :class:`~cocreate_ma.world.events.Event`, in world terms). Both seats'
    infos share the same objects.

    ## Starting state
    Hands at reach 0.3, height 0.5, open, each jittered by up to
    ``posture_jitter`` from the reset seed. ``ball_start`` decides where the
    ball is: held by ``"seat_0"`` or ``"seat_1"``, resting in the ``"middle"``,
    or ``"random"`` (one of the two seats, drawn from the seed). ``reset(seed,
    options)`` fully determines everything after it; ``options`` may override
    ``ball_start``.

    ## Arguments
    ``render_mode`` (``"rgb_array"``: a side view as a ``uint8`` array, drawn
    by :mod:`cocreate_ma.world.render`; ``"human"``: the same in a pygame window,
    each frame held until the wall clock reaches its simulated time, so it
    plays in real time; :mod:`cocreate_ma.environment.display`), ``duration_s``,
    ``max_cycles``, ``ball_start``, ``posture_jitter``, ``render_size``,
    ``events`` (an :class:`~cocreate_ma.world.events.EventConfig`), ``world`` (a
    :class:`~cocreate_ma.world.physics.WorldConfig`, or the name of a world of
    :data:`~cocreate_ma.world.config.WORLD_PRESETS`, whose fields the keywords
    then override; by default ``DEFAULT_WORLD``) or any ``WorldConfig`` field as
    a keyword (e.g. ``control_hz=10``), ``reward_fn`` (see above; None: rewards 0).

    ## Physics client
    Each env owns one pybullet client. ``close()`` releases it; an env
    dropped without ``close()`` releases it when garbage-collected.

    ## Version history
    v0: first version.
    """

    metadata: dict[str, Any] = {  # noqa: RUF012 - PettingZoo reads a class attribute
        "name": ENV_ID,  # the id it is registered under with PettingZoo
        "render_modes": ["rgb_array", "human"],
        "render_fps": 20,
        "is_parallelizable": True,
    }

    def __init__(
        self,
        render_mode: str | None = None,
        duration_s: float = 180.0,
        max_cycles: int | None = None,
        ball_start: str = "random",
        posture_jitter: float = 0.05,
        render_size: tuple[int, int] = (640, 360),
        events: EventConfig | None = None,
        world: WorldConfig | str | None = None,
        reward_fn: RewardFn | None = None,
        **world_kwargs: Any,
    ) -> None:
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(
                f"render_mode must be one of {self.metadata['render_modes']} or None, "
                f"got {render_mode!r}"
            )
        if ball_start not in BALL_STARTS:
            raise ValueError(f"ball_start must be one of {BALL_STARTS}, got {ball_start!r}")
        if isinstance(world, WorldConfig) and world_kwargs:
            raise ValueError("give either world=WorldConfig(...) or its fields, not both")
        unknown = set(world_kwargs) - set(WorldConfig.__dataclass_fields__)
        if unknown:
            raise TypeError(f"unknown argument(s) {sorted(unknown)} for CoCreationEnv")
        if not (world is None or isinstance(world, WorldConfig | str)):
            raise TypeError(f"world must be a WorldConfig or a name, got {type(world).__name__}")
        config = (
            world
            if isinstance(world, WorldConfig)
            else world_preset(world or "default", **world_kwargs)
        )
        _check_world(config)
        if max_cycles is None:
            if not (math.isfinite(duration_s) and duration_s * config.control_hz >= 0.5):
                raise ValueError(
                    f"duration_s must be finite and at least one control step "
                    f"({1 / config.control_hz:g} s), got {duration_s}"
                )
            max_cycles = round(duration_s * config.control_hz)
        if max_cycles <= 0:
            raise ValueError(f"max_cycles must be positive, got {max_cycles}")
        self.render_mode = render_mode
        self.max_cycles = max_cycles
        self.ball_start = ball_start
        self.posture_jitter = float(posture_jitter)
        self.render_size = (int(render_size[0]), int(render_size[1]))
        self.possible_agents = list(AGENTS)
        self.agents: list[str] = []
        self._world = World(config)
        _release_when_collected(self)
        self._detector = EventDetector(events)
        low, high = obs_layout.bounds()
        self.observation_spaces = {a: spaces.Box(low, high, dtype=np.float32) for a in AGENTS}
        self.action_spaces = {a: spaces.Box(0.0, 1.0, (3,), dtype=np.float32) for a in AGENTS}
        self.state_space = spaces.Box(*obs_layout.state_bounds(config), dtype=np.float32)
        if reward_fn is not None and not callable(reward_fn):
            raise TypeError(f"reward_fn must be callable, got {type(reward_fn).__name__}")
        self.reward_fn = reward_fn
        self._targets = [[0.0, 0.0, 0.0], [0.0, 0.0, 0.0]]  # plain floats: set every step
        self._observe = obs_layout.Observer(config)
        self._cycle = 0
        self._state: WorldState | None = None
        self._display: Display | None = None
        self.metadata = {**self.metadata, "render_fps": config.control_hz}

    # ----------------------------------------------------------------- spaces
    def observation_space(self, agent: str) -> spaces.Space[Any]:
        """The observation space of a seat."""
        return self.observation_spaces[agent]

    def action_space(self, agent: str) -> spaces.Space[Any]:
        """The action space of a seat."""
        return self.action_spaces[agent]

    @property
    def world(self) -> World:
        """The underlying world (for tests, rendering and benchmarks)."""
        return self._world

    @property
    def event_config(self) -> EventConfig:
        """The event detector's thresholds."""
        return self._detector.config

    @property
    def state_now(self) -> WorldState:
        """The world state after the last reset or step."""
        if self._state is None:
            raise RuntimeError("call reset() first")
        return self._state

    # ----------------------------------------------------------------- episode
    def reset(
        self, seed: int | None = None, options: Mapping[str, Any] | None = None
    ) -> tuple[dict[str, np.ndarray], dict[str, dict[str, Any]]]:
        """Start a new episode; ``seed`` determines everything after it."""
        options = dict(options or {})
        ball_start = options.pop("ball_start", self.ball_start)
        if ball_start not in BALL_STARTS:
            raise ValueError(f"ball_start must be one of {BALL_STARTS}, got {ball_start!r}")
        rng = np.random.default_rng(seed)
        postures = np.array([[0.3, 0.5, 0.2], [0.3, 0.5, 0.2]])
        postures[:, :2] += rng.uniform(-self.posture_jitter, self.posture_jitter, (2, 2))
        if ball_start == "random":
            ball_start = AGENTS[int(rng.integers(2))]
        holder = AGENTS.index(ball_start) if ball_start in AGENTS else -1
        cfg = self._world.config
        self._world.reset(postures, holder, np.array([0.0, cfg.rest_z(0.0)]))
        self._targets = postures.tolist()
        if holder >= 0:
            self._targets[holder][2] = 0.8
        self._world.set_targets(self._targets)
        self._cycle = 0
        self.agents = list(AGENTS)
        self._state = self._world.state()
        self._detector.reset(self._state)
        if isinstance(self.reward_fn, ResettableReward):
            self.reward_fn.reset()
        if self.render_mode == "human":
            self.render()
        return self._observations(self._state), self._infos(self._state, ())

    def step(
        self, actions: Mapping[str, Any]
    ) -> tuple[
        dict[str, np.ndarray],
        dict[str, float],
        dict[str, bool],
        dict[str, bool],
        dict[str, dict[str, Any]],
    ]:
        """Apply both seats' target postures and advance one control step."""
        if not self.agents:
            raise RuntimeError("the episode is over: call reset() before step()")
        self._set_actions(actions)
        self._world.set_targets(self._targets)
        state = self._world.step()
        self._state = state
        events = tuple(self._detector.update(state))
        self._cycle += 1
        done = self._cycle >= self.max_cycles
        obs = self._observations(state)
        infos = self._infos(state, events)
        rewards = self._rewards(state, events)
        terminations = dict.fromkeys(self.agents, False)
        truncations = dict.fromkeys(self.agents, done)
        if done:
            self.agents = []
        if self.render_mode == "human":
            self.render()
        return obs, rewards, terminations, truncations, infos

    def _set_actions(self, actions: Mapping[str, Any]) -> None:
        # Every action is checked before any is applied: a bad one for seat 1
        # must not leave seat 0's target changed.
        if not isinstance(actions, Mapping):
            raise ValueError(f"actions must be a dict keyed by agent, got {type(actions).__name__}")
        checked = [(agent, self.check_action(agent, value)) for agent, value in actions.items()]
        for agent, target in checked:
            self._targets[_SEAT[agent]] = target  # a new row: a copy of the old list keeps its rows

    def check_action(self, agent: str, value: Any) -> list[float]:
        """The target an action sets for a live seat, clipped to [0, 1].

        Raises:
            ValueError: Unknown or finished agent, not numeric, a shape other
                than (3,), or a NaN or infinite value (naming agent and value).
        """
        if agent not in self.agents:
            raise ValueError(
                f"unknown agent {agent!r} in actions (live agents: {self.agents}); value {value!r}"
            )
        return target_of(agent, value)

    def _rewards(self, state: WorldState, events: tuple[Event, ...]) -> dict[str, float]:
        rewards = dict.fromkeys(self.agents, 0.0)
        if self.reward_fn is None:
            return rewards
        given = self.reward_fn(state, events)
        for agent, value in given.items():
            if agent not in rewards or not math.isfinite(float(value)):
                raise ValueError(
                    f"reward_fn gave {value!r} for {agent!r}: give finite numbers for "
                    f"{self.agents} only"
                )
            rewards[agent] = float(value)
        return rewards

    def state(self) -> np.ndarray:
        """The global state after the last reset or step (see ``## State``).

        Raises:
            RuntimeError: Before the first ``reset()`` (or after ``close()``).
        """
        state = self.state_now
        fraction = min(self._cycle / self.max_cycles, 1.0)
        return obs_layout.state_vector(state, self._targets, fraction, self._world.config)

    # ----------------------------------------------------------------- views
    def _observations(self, state: WorldState) -> dict[str, np.ndarray]:
        vecs = self._observe(state)
        return {AGENTS[0]: vecs[0], AGENTS[1]: vecs[1]}

    def _infos(self, state: WorldState, events: tuple[Event, ...]) -> dict[str, dict[str, Any]]:
        info = {"t_s": state.t_s, "state": state, "events": events}
        return {agent: info for agent in AGENTS}

    # ----------------------------------------------------------------- rendering
    def render(self) -> np.ndarray | None:
        """Render the side view: an RGB array, or a frame in a window (``"human"``)."""
        if self.render_mode is None:
            return None
        if self._state is None:
            raise RuntimeError("call reset() before render()")
        if self._display is None:
            from cocreate_ma.environment.display import Display

            duration_s = self.max_cycles / self._world.config.control_hz
            self._display = Display(
                self.render_mode, self._world.config, self.render_size, duration_s
            )
        return self._display.render(self._state)

    def close(self) -> None:
        """Release the physics client and any window; the env needs reset() again."""
        self._world.close()
        self.agents = []
        self._state = None
        if self._display is not None:
            self._display.close()

    def __setstate__(self, state: dict[str, Any]) -> None:
        self.__dict__.update(state)
        _release_when_collected(self)  # the copy connects its own client in reset()

    def __getstate__(self) -> dict[str, Any]:
        # The copy gets no physics client (see World): it starts at reset().
        state = self.__dict__.copy()
        state["agents"] = []
        state["_state"] = None
        return state


def _check_world(config: WorldConfig) -> None:
    """Refuse non-finite numbers and runaway step rates (WorldConfig checks the rest)."""
    for name, value in vars(config).items():
        if isinstance(value, float) and not math.isfinite(value):
            raise ValueError(f"{name} must be finite, got {value}")
        if isinstance(value, float) and name in ("physics_hz", "control_hz", "solver_iterations"):
            raise ValueError(f"{name} must be an integer, got {value}")
    if config.substeps > MAX_SUBSTEPS:
        raise ValueError(
            f"physics_hz / control_hz must be at most {MAX_SUBSTEPS}, got "
            f"{config.physics_hz} / {config.control_hz}"
        )


def _release_when_collected(env: CoCreationEnv) -> None:
    """Disconnect the env's physics client when the env is garbage-collected.

    The finalizer holds the world, not the env, so it does not keep the env
    alive; ``close()`` stays the prompt way, and closing twice is harmless.
    """
    weakref.finalize(env, env.world.close)

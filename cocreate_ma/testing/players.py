"""The conformance check of a player: ``check_player(MyPartner)``.

``check_player`` plays your player in ordinary sessions
(:func:`cocreate_ma.session.run_session`, in memory) against a
random-action player, in each seat, and checks the contract of
:class:`cocreate_ma.players.contracts.Player`:

- it has ``reset``, ``act`` and ``observe`` methods;
- every action is a finite float array of shape (3,) within [0, 1];
- ``Decision.info`` is a mapping that a trajectory can store (JSON);
- the same seed gives the same decisions, whatever the global RNGs hold;
- the player never touches the global RNGs (``random``, ``numpy.random``);
- a pickled copy taken mid-session continues exactly as the original.
"""

from __future__ import annotations

import json
import pickle
import random
from collections.abc import Callable, Mapping
from typing import Any

import numpy as np

from cocreate_ma.players.baselines import RandomPlayer
from cocreate_ma.players.contracts import Decision, Player, Step, contract_problems, info_fields
from cocreate_ma.record.schema import to_json


class _Watched:
    """A player seen through the checks: each decision is checked as it is made, and kept."""

    live = False

    def __init__(self, player: Player, name: str) -> None:
        self.player = player
        self.info_fields = info_fields(player)
        self._name = name
        self._decisions: list[Decision] = []

    def reset(self, seed: int | np.random.SeedSequence | None = None) -> None:
        self.player.reset(seed)

    def act(self, observation: np.ndarray) -> Decision:
        decision = self.player.act(observation)
        _check_decision(decision, len(self._decisions), self._name)
        self._decisions.append(decision)
        return decision

    def observe(self, step: Step) -> None:
        self.player.observe(step)


def _check_decision(decision: Any, i: int, name: str) -> None:
    assert isinstance(decision, Decision), f"{name}.act returned {type(decision)}"
    action = np.asarray(decision.action)
    assert action.shape == (3,), f"{name}: action {i} has shape {action.shape}"
    assert np.all(np.isfinite(action)), f"{name}: action {i} is not finite: {action}"
    assert np.all((action >= 0) & (action <= 1)), f"{name}: action {i} not in [0, 1]"
    assert isinstance(decision.info, Mapping), f"{name}: info {i} is not a mapping"
    try:
        json.loads(to_json(dict(decision.info)))
    except (TypeError, ValueError) as exc:
        raise AssertionError(f"{name}: info {i} cannot be stored: {exc}") from exc


def _rollout(
    factory: Callable[..., Player], params: Mapping[str, Any], seed: int, steps: int, seat: int
) -> tuple[list[Decision], Player]:
    """Play a session of ``steps`` control steps against a random player; return decisions, player.

    The session is the ordinary one (:func:`cocreate_ma.session.run_session`,
    seeded as every session is), kept in memory.
    """
    import cocreate_ma
    from cocreate_ma.session import run_session

    name = getattr(factory, "__name__", repr(factory))
    watched = _Watched(factory(**params), name)
    other = RandomPlayer()
    players: list[Player] = [watched, other] if seat == 0 else [other, watched]
    env = cocreate_ma.parallel_env(max_cycles=steps, ball_start="random")
    try:
        run_session(env, players, seed)
    finally:
        env.close()
    return watched._decisions, watched.player


def _same(a: Decision, b: Decision) -> bool:
    return bool(np.array_equal(np.asarray(a.action), np.asarray(b.action))) and to_json(
        dict(a.info)
    ) == to_json(dict(b.info))


def check_player(
    factory: Callable[..., Player],
    params: Mapping[str, Any] | None = None,
    *,
    steps: int = 400,
    seed: int = 0,
) -> None:
    """Check that ``factory(**params)`` makes a well-behaved player, in both seats.

    Args:
        factory: The player's class (or a factory function).
        params: Keyword parameters for it.
        steps: Control steps per rollout (400 = 20 simulated seconds).
        seed: Seed of the rollouts.

    Raises:
        AssertionError: What broke, and where.
    """
    params = dict(params or {})
    name = getattr(factory, "__name__", repr(factory))
    _check_methods(factory, params, name)
    for seat in (0, 1):
        random.seed(1)
        np.random.seed(1)
        py_state, np_state = random.getstate(), np.random.get_state()
        first, _player = _rollout(factory, params, seed, steps, seat)
        assert random.getstate() == py_state, f"{name} used the global `random` RNG"
        after = np.random.get_state()
        assert all(np.array_equal(x, y) for x, y in zip(np_state, after, strict=True)), (
            f"{name} used the global numpy RNG (np.random.*); use its own Generator"
        )
        np.random.seed(99)
        again, _ = _rollout(factory, params, seed, steps, seat)
        pairs = enumerate(zip(first, again, strict=False))
        diverged = next((i for i, (a, b) in pairs if not _same(a, b)), None)
        assert diverged is None and len(first) == len(again), (
            f"{name} (seat {seat}): same seed, different decisions from step {diverged}"
        )
        _check_pickle(factory, params, seed, steps, seat, name)


def _check_methods(factory: Callable[..., Player], params: Mapping[str, Any], name: str) -> None:
    try:
        player = factory(**params)
    except Exception as exc:
        raise AssertionError(f"{name}(**{params!r}) raised {type(exc).__name__}: {exc}") from exc
    problems = contract_problems(player)
    assert not problems, f"{name} is not a Player: {'; '.join(problems)}"


def _check_pickle(
    factory: Callable[..., Player],
    params: Mapping[str, Any],
    seed: int,
    steps: int,
    seat: int,
    name: str,
) -> None:
    half = steps // 2
    _, player = _rollout(factory, params, seed, half, seat)
    try:
        clone = pickle.loads(pickle.dumps(player))
    except Exception as exc:
        raise AssertionError(f"{name} is not picklable: {exc}") from exc
    # Feed both the same made-up inputs, the clock going on: they must answer the same.
    rng = np.random.default_rng(seed)
    dt_s = 1 / 20
    for k in range(50):
        obs = rng.uniform(0, 1, 17).astype(np.float32)
        a, b = player.act(obs), clone.act(obs)
        assert _same(a, b), f"{name}: a pickled copy decides differently ({k} steps on)"
        step = Step((half + 1 + k) * dt_s, seat, obs, ())
        player.observe(step)
        clone.observe(step)

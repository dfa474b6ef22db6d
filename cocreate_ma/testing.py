"""Conformance checks and scripted performances for plugin authors (use them in your tests).

``check_player(MyPartner)`` plays your player in ordinary sessions
(:func:`cocreate_ma.session.run_session`, in memory) against a
random-action player, in each seat, and checks the contract of
:class:`cocreate_ma.players.contracts.Player`:

- it has ``reset``, ``act`` and ``observe`` methods;
- every action is a finite float array of shape (3,) within [0, 1];
- ``Decision.info`` is a mapping that a trajectory can store (JSON);
- the same seed gives the same decisions, whatever the global RNGs hold;
- the player never touches the global RNGs (``random``, ``numpy.random``);
- a pickled copy taken mid-session continues exactly as the original.

``perform(script)`` plays a *script* in the real env and returns the
trajectory: a script is a list of segments ``(seconds, seat_0 target,
seat_1 target)``, each target a posture ``(reach, height, grasp)`` held for
that long (grasp :data:`CLOSED` or :data:`OPEN`). Write a game's script for
seat 0 as the initiator; ``perform(script, swap=True)`` plays it with the
seats' roles exchanged. ``check_detector(detect, game=my_game)`` performs
``my_game(k)`` (k cycles) and checks that the detector finds k cycles, with
the right initiator, and nothing in the near misses you give it.

Every check raises ``AssertionError`` with a message that says what broke.
"""

from __future__ import annotations

import json
import pickle
import random
from collections.abc import Callable, Mapping, Sequence
from typing import Any

import numpy as np

from cocreate_ma.players.baselines import RandomPlayer, Still
from cocreate_ma.players.contracts import Decision, Player, Step, contract_problems, info_fields
from cocreate_ma.record.trajectory import Trajectory, to_json

#: Grasp targets of a script: a closed hand (holds a ball it touches), an open one.
CLOSED, OPEN = 0.8, 0.0
#: A target posture (reach, height, grasp), ego-centric as in an action.
Posture = tuple[float, float, float]
#: One segment of a script: (seconds, seat_0 target, seat_1 target).
Segment = tuple[float, Posture, Posture]
#: A game's script as a function of its number of cycles.
Game = Callable[[int], Sequence[Segment]]


class Scripted:
    """One seat of a script: holds each segment's target for its duration.

    Args:
        script: The joint script (segments for both seats).
        seat: Which seat's targets to play.
    """

    info_fields = ()

    def __init__(self, script: Sequence[Segment], seat: int) -> None:
        self.ends = np.cumsum([seg[0] for seg in script])
        self.targets = [seg[1 + seat] for seg in script]
        self.t_s = 0.0

    def reset(self, seed: int | np.random.SeedSequence | None = None) -> None:
        """Start the script again (it uses no randomness)."""
        self.t_s = 0.0

    def act(self, observation: np.ndarray) -> Decision:
        """The target of the segment under way (the last one once the script is over)."""
        ends = self.ends
        i = min(int(np.searchsorted(ends, self.t_s + 1e-9, side="right")), len(ends) - 1)
        return Decision(np.array(self.targets[i], dtype=float))

    def observe(self, step: Step) -> None:
        """Keep the time."""
        self.t_s = step.t_s


def swap_seats(script: Sequence[Segment]) -> list[Segment]:
    """The same script with the two seats' roles exchanged."""
    return [(seconds, b, a) for seconds, a, b in script]


def perform(
    script: Sequence[Segment],
    ball_start: str = "seat_0",
    *,
    swap: bool = False,
    seed: int = 0,
    **env_kwargs: Any,
) -> Trajectory:
    """Play a script in the real env (no posture jitter); return its trajectory.

    Args:
        script: Segments ``(seconds, seat_0 target, seat_1 target)``.
        ball_start: Where the ball starts (``"seat_0"``, ``"seat_1"``,
            ``"middle"``), seen from the script as written.
        swap: Play it with the seats' roles exchanged (the ball start too).
        seed: The session's seed.
        **env_kwargs: Further env arguments (e.g. ``floor_slope_deg=0``).

    Returns:
        The trajectory of a session that lasts the script plus half a second.
    """
    import cocreate_ma
    from cocreate_ma.session import run_session

    if swap:
        script = swap_seats(script)
        ball_start = {"seat_0": "seat_1", "seat_1": "seat_0"}.get(ball_start, ball_start)
    seconds = float(sum(seg[0] for seg in script)) + 0.5
    env_kwargs.setdefault("posture_jitter", 0.0)
    env = cocreate_ma.parallel_env(duration_s=seconds, ball_start=ball_start, **env_kwargs)
    try:
        return run_session(env, [Scripted(script, 0), Scripted(script, 1)], seed=seed)
    finally:
        env.close()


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


def mirror_trajectory(trajectory: Any) -> Any:
    """The same session seen with the seats exchanged (x mirrored).

    Every ``seat0_*`` column becomes ``seat1_*`` and back, world x positions
    and velocities change sign (and so does the ball's spin), the holder and
    every event's seat are swapped. A detector that treats the seats alike
    finds the same games in it with the initiators swapped.
    """
    import pyarrow as pa

    from cocreate_ma.record.trajectory import Trajectory

    table = trajectory.table
    swap = {0: 1, 1: 0, -1: -1}
    columns: dict[str, Any] = {}
    for name in table.column_names:
        if name.startswith("seat0_"):
            source = "seat1_" + name[6:]
        elif name.startswith("seat1_"):
            source = "seat0_" + name[6:]
        else:
            source = name
        values = table.column(source).to_pylist()
        if source.endswith(("_x_m", "_vx_m_s")) or source == "ball_spin_rad_s":
            values = [-v for v in values]
        if name == "holder":
            values = [swap[v] for v in values]
        if name == "events":
            values = [
                [
                    {
                        **e,
                        "seat": None if e["seat"] is None else 1 - e["seat"],
                        "subject": {"seat_0": "seat_1", "seat_1": "seat_0"}.get(
                            e["subject"], e["subject"]
                        ),
                        "x_m": -e["x_m"],
                        "vx_m_s": -e["vx_m_s"],
                    }
                    for e in row
                ]
                for row in values
            ]
        columns[name] = values
    return Trajectory(trajectory.meta, pa.table(columns, schema=table.schema))


def check_detector(
    detect: Callable[[Any], Any],
    game: Game | None = None,
    *,
    cycles: Sequence[int] = (1, 2, 3),
    near_misses: Sequence[Sequence[Segment]] = (),
    ball_start: str = "seat_0",
    seeds: tuple[int, ...] = (0, 1),
    seconds: float = 30.0,
) -> None:
    """Check a game detector on scripted performances and on real sessions.

    With ``game``, a function that returns the script of ``k`` cycles of the
    game initiated by seat 0 (see :func:`perform`), for each ``k`` in
    ``cycles``, played as written and with the seats swapped:

    - the detector finds it exactly once, with ``k`` cycles and the
      performing initiator (seat 0, or seat 1 when swapped), reciprocated
      exactly when ``k >= 2``;

    and each script in ``near_misses`` (something that looks like the game but
    is not one), played both ways, is found nowhere.

    Then, on sessions of random-action players (``seeds``, ``seconds`` long)
    and on one in which nothing happens, and on every performance above:

    - it returns a list of :class:`~cocreate_ma.games.base.Detection`, each
      with seats (0, 1), an initiator 0 or 1, at least one cycle, cycles in
      time order inside the session;
    - it is deterministic and does not modify the trajectory;
    - it treats the seats alike: on the seat-mirrored trajectory it finds the
      same runs with the initiator swapped.

    Args:
        detect: The detector, ``detect(trajectory) -> list[Detection]``.
        game: ``game(k)`` -> the script of k cycles, seat 0 initiating.
        cycles: The numbers of cycles to perform.
        near_misses: Scripts in which the detector must find nothing.
        ball_start: Where the ball starts in ``game``'s and the near misses'
            scripts (``"seat_0"``, ``"seat_1"`` or ``"middle"``).
        seeds: Seeds of the random-action sessions.
        seconds: Their length in simulated seconds.

    Raises:
        AssertionError: What broke (the performance, what was expected, what
            was found).
    """
    import cocreate_ma
    from cocreate_ma.session import run_session

    name = getattr(detect, "__module__", repr(detect))
    for k in cycles if game is not None else ():
        for swap in (False, True):
            assert game is not None
            found = _check_detections(detect, perform(game(k), ball_start, swap=swap), name)
            got = [(d.n_cycles, d.initiator, d.reciprocated) for d in found]
            want = [(k, int(swap), k >= 2)]
            assert got == want, (
                f"{name}: {k} cycle(s) performed with seat {int(swap)} initiating; "
                f"expected (cycles, initiator, reciprocated) {want}, found {got}"
            )
    for i, script in enumerate(near_misses):
        for swap in (False, True):
            found = _check_detections(detect, perform(script, ball_start, swap=swap), name)
            assert not found, (
                f"{name}: near miss {i}{' (seats swapped)' if swap else ''} was found: "
                + "; ".join(f"{d.game} {d.n_cycles} cycle(s) from {d.start_s:.1f} s" for d in found)
            )
    sessions = []
    for seed in seeds:
        env = cocreate_ma.parallel_env(duration_s=seconds, ball_start="random")
        sessions.append(run_session(env, [RandomPlayer(0.5), RandomPlayer(0.5)], seed))
        env.close()
    env = cocreate_ma.parallel_env(duration_s=3.0, ball_start="middle")
    sessions.append(run_session(env, [Still(), Still()], 0))
    env.close()
    for trajectory in sessions:
        _check_detections(detect, trajectory, name)


def _check_detections(detect: Callable[[Any], Any], trajectory: Trajectory, name: str) -> list[Any]:
    """Check the detections' form, determinism and seat symmetry; return them."""
    from cocreate_ma.games.base import Detection
    from cocreate_ma.record.trajectory import tables_equal

    before = trajectory.table
    found = detect(trajectory)
    assert tables_equal(before, trajectory.table), f"{name} modified the trajectory"
    assert isinstance(found, list), f"{name} returned {type(found).__name__}, not a list"
    end = float(trajectory.column("t_s")[-1])
    for d in found:
        assert isinstance(d, Detection), f"{name} returned a {type(d).__name__}"
        assert d.seats == (0, 1) and d.initiator in (0, 1), f"{name}: bad seats in {d}"
        assert d.cycles, f"{name}: a detection without cycles"
        times = [(c.start_s, c.end_s) for c in d.cycles]
        assert all(0 <= s <= e <= end + 1e-9 for s, e in times), f"{name}: cycle times {times}"
        assert times == sorted(times), f"{name}: cycles out of order"
    again = detect(trajectory)
    assert [x.as_dict() for x in again] == [x.as_dict() for x in found], (
        f"{name} is not deterministic"
    )
    mirrored = detect(mirror_trajectory(trajectory))
    expected = [(d.game, 1 - d.initiator, d.n_cycles, d.start_s) for d in found]
    got = [(d.game, d.initiator, d.n_cycles, d.start_s) for d in mirrored]
    assert got == expected, f"{name} does not treat the seats alike: {expected} vs {got}"
    return list(found)

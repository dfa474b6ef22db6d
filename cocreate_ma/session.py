"""The one loop: an env and two players -> a trajectory.

A session killed part-way (a signal, a crash, a power cut) can be resumed
into the same directory (``SessionOptions(resume=True)``; ``cocreate run --resume``). The
session is re-run from its seed: the env and every simulated player are
deterministic, so the replayed steps are compared with the recorded rows and
nothing is written until the record's end is reached; from there the
session goes on and the record grows. The result is the trajectory an
uninterrupted session would have written. A seat whose player is ``live``
(a person: :class:`~cocreate_ma.players.contracts.LiveSeat`) cannot be re-run: during the
replay that seat's recorded actions are applied instead of asking the
player, and the player takes over live from the last recorded step.
"""

from __future__ import annotations

import contextlib
import gc
import os
import signal
import threading
import time
from collections.abc import Callable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING, Any

import numpy as np
from threadpoolctl import threadpool_limits

from cocreate_ma.players.contracts import (
    Decision,
    LiveSeat,
    Player,
    Step,
    UsesWorld,
    info_fields,
)
from cocreate_ma.record.provenance import env_parameters, player_parameters, versions
from cocreate_ma.record.trajectory import Trajectory, row_info
from cocreate_ma.record.writer import TrajectoryWriter

if TYPE_CHECKING:
    from cocreate_ma.environment.parallel import CoCreationEnv
    from cocreate_ma.scenario.spec import Scenario


def spawn_seeds(seed: int) -> tuple[int, np.random.SeedSequence, np.random.SeedSequence]:
    """The env's seed and each seat's SeedSequence, all from one seed."""
    env_ss, seat0, seat1 = np.random.SeedSequence(seed).spawn(3)
    return int(env_ss.generate_state(1)[0]), seat0, seat1


@dataclass(frozen=True)
class SessionOptions:
    """How a session is recorded and watched; what is run is the env (or scenario) and players.

    Attributes:
        out_dir: Directory to write the trajectory to, or None for memory only.
        meta: Extra sidecar content (e.g. the scenario). The sidecar always
            records the seed, package versions, every env parameter and each
            player's class and parameters.
        decisions: With ``out_dir``, also write each decision's snapshot
            (:class:`~cocreate_ma.record.decisions.DecisionRecorder`).
        progress: Show a progress bar on stderr.
        on_step: Called with the env after the reset and after every step
            (e.g. to render video frames).
        overwrite: Replace a trajectory already in ``out_dir`` (otherwise
            that is a ``FileExistsError``).
        resume: Continue the interrupted trajectory in ``out_dir`` (see the
            module docstring); a replayed step that differs from the record
            raises :class:`~cocreate_ma.record.trajectory.TrajectoryError`.
    """

    out_dir: str | os.PathLike[str] | None = None
    meta: Mapping[str, Any] = field(default_factory=dict)
    decisions: bool = False
    progress: bool = False
    on_step: Callable[[CoCreationEnv], None] | None = None
    overwrite: bool = False
    resume: bool = False


def run_session(
    env: CoCreationEnv,
    players: Sequence[Player],
    seed: int,
    options: SessionOptions | None = None,
) -> Trajectory:
    """Run one session until the env truncates it; return its trajectory.

    Everything random is spawned from ``seed``: the env's reset and each
    player's generator. The loop never asks who sits in a seat. If a player
    or the env raises, the rows recorded so far are kept on disk (the sidecar
    says ``"aborted"``) and the error propagates; the decision record, when
    asked for, is finished whatever happens.

    Args:
        env: The environment (it is reset here).
        players: The players of ``seat_0`` and ``seat_1``.
        seed: The session's seed.
        options: Where and how the session is recorded (default: in memory only).
    """
    options = options or SessionOptions()
    on_step = options.on_step
    recorder = None
    if options.decisions and options.out_dir is not None:
        from cocreate_ma.record.decisions import DecisionRecorder

        recorder = DecisionRecorder(players, options.out_dir, then=on_step)
        on_step = recorder
    try:
        return _run(env, players, seed, options, on_step)
    finally:
        if recorder is not None:
            recorder.close()  # what was decided is kept even if the session failed


def _run(
    env: CoCreationEnv,
    players: Sequence[Player],
    seed: int,
    options: SessionOptions,
    on_step: Callable[[CoCreationEnv], None] | None,
) -> Trajectory:
    env_seed, *seat_seeds = spawn_seeds(seed)
    agents = tuple(env.possible_agents)
    step = 0
    fields = [info_fields(p) for p in players]
    hz = env.world.config.control_hz
    # Players are reset before their parameters are recorded: a player that
    # draws its parameters from its seed (the naive participant) then
    # records the values it plays with, not its population's medians.
    for player, seat_seed in zip(players, seat_seeds, strict=True):
        if isinstance(player, UsesWorld):
            player.use_world(env.world.config)
        player.reset(seat_seed)
    recorded = {
        **options.meta,
        "seed": seed,
        "versions": versions(),
        "env": env_parameters(env),
        "players": [player_parameters(p) for p in players],
    }
    writer = TrajectoryWriter(
        recorded,
        fields,
        options.out_dir,
        flush_every=hz,
        overwrite=options.overwrite,
        resume=options.resume,
    )
    live = [isinstance(p, LiveSeat) and bool(p.live) for p in players]
    bar = _progress_bar(env.max_cycles) if options.progress else None
    start = time.perf_counter()
    # One BLAS thread: the agent's products are small, and a multithreaded
    # BLAS made them 10-20x slower on a loaded machine; sessions run in
    # parallel side by side instead (see sweep.py).
    limits = threadpool_limits(limits=1, user_api="blas")
    try:
        with sigterm_interrupts(), old_objects_frozen():
            observations, infos = env.reset(seed=env_seed)
            writer.append(0, env.state_now, None, ({}, {}), ())
            if on_step is not None:
                on_step(env)
            step = 0
            seats, replays = list(enumerate(zip(players, agents, strict=True))), any(live)
            while env.agents:
                recorded_row = writer.recorded_row() if replays else None
                decisions = [
                    _recorded(recorded_row, seat)
                    if live[seat] and recorded_row is not None
                    else p.act(observations[a])
                    for seat, (p, a) in seats
                ]
                actions = np.array([d.action for d in decisions], dtype=float)
                observations, _, _, _, infos = env.step(dict(zip(agents, actions, strict=True)))
                step += 1
                info = infos[agents[0]]
                events, t_s = info["events"], info["t_s"]
                for seat, (player, agent) in seats:
                    player.observe(Step(t_s, seat, observations[agent], events))
                writer.append(step, env.state_now, actions, [d.info for d in decisions], events)
                if on_step is not None:
                    on_step(env)
                if bar is not None:
                    bar.update(1)
    except KeyboardInterrupt as exc:
        writer.abort(str(exc) or "interrupted (SIGINT)", status="interrupted")
        raise
    except BaseException as exc:
        writer.abort(f"{type(exc).__name__}: {exc}")
        raise
    finally:
        limits.restore_original_limits()
        if bar is not None:
            bar.close()
    return writer.close(wall_s=time.perf_counter() - start, steps=step)


def run_scenario(
    spec: Scenario,
    seed: int,
    players: Sequence[Player] | None = None,
    options: SessionOptions | None = None,
    *,
    duration_s: float | None = None,
) -> Trajectory:
    """Run one session of a scenario (:func:`run_session` in the scenario's env).

    The sidecar holds the scenario, then ``options.meta``, then ``duration_s``
    (as run). The env is closed whatever happens.

    Args:
        spec: The scenario.
        seed: The session's seed.
        players: The two seats' players (default: the scenario's).
        options: Where and how the session is recorded (default: in memory only).
        duration_s: Simulated seconds (default: the scenario's); it makes the
            env, so it is the scenario's, not a recording option.
    """
    options = options or SessionOptions()
    players = spec.make_players() if players is None else list(players)
    env = spec.make_env(duration_s=duration_s)
    recorded = {
        "scenario": spec.as_dict(),
        **options.meta,
        "duration_s": env.max_cycles / env.world.config.control_hz,
    }
    try:
        return run_session(env, players, seed, replace(options, meta=recorded))
    finally:
        env.close()


@contextlib.contextmanager
def old_objects_frozen() -> Iterator[None]:
    """Within the block, the garbage collector leaves the objects made before it alone.

    A session makes few objects that outlive a step, but a full collection
    scans every object of the process (the modules, the players' tables):
    two of them cost a first 3-minute session 60-90 ms. They stay frozen
    (:func:`gc.freeze`) until the block ends; freed objects are still freed
    at once, only cycles among them wait until then. Does nothing if
    something else froze objects before.
    """
    if gc.get_freeze_count():
        yield
        return
    gc.freeze()
    try:
        yield
    finally:
        gc.unfreeze()


class Interrupted(KeyboardInterrupt):
    """A session stopped by SIGTERM (handled as SIGINT is)."""


@contextlib.contextmanager
def sigterm_interrupts() -> Iterator[None]:
    """Within the block, SIGTERM raises :class:`Interrupted` (main thread only).

    :class:`Interrupted` is a ``KeyboardInterrupt``, so whatever cleans up
    after Ctrl-C (a session's record, a study's workers) runs for SIGTERM too.
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return

    def interrupt(signum: int, _frame: Any) -> None:
        raise Interrupted(f"interrupted ({signal.Signals(signum).name})")

    previous = signal.signal(signal.SIGTERM, interrupt)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)


def _recorded(row: Mapping[str, Any], seat: int) -> Decision:
    """A live seat's recorded decision, replayed while a session resumes."""
    p = f"seat{seat}_"
    action = np.array([row[p + "action_" + n] for n in ("reach", "height", "grasp")])
    return Decision(action, row_info(row, seat))


def _progress_bar(total: int) -> Any:
    from tqdm import tqdm

    return tqdm(total=total, unit="step", leave=False, dynamic_ncols=True)

"""The one loop: an env and two players -> a trajectory."""

from __future__ import annotations

import os
import time
from collections.abc import Callable, Mapping, Sequence
from typing import Any

import numpy as np
from threadpoolctl import threadpool_limits

from cocreate_ma.environment import AGENTS, CoCreationEnv
from cocreate_ma.interfaces import Player, Step
from cocreate_ma.provenance import env_parameters, player_parameters, versions
from cocreate_ma.trajectory import Trajectory, TrajectoryWriter


def spawn_seeds(seed: int) -> tuple[int, np.random.SeedSequence, np.random.SeedSequence]:
    """The env's seed and each seat's SeedSequence, all from one seed."""
    env_ss, seat0, seat1 = np.random.SeedSequence(seed).spawn(3)
    return int(env_ss.generate_state(1)[0]), seat0, seat1


def run_session(
    env: CoCreationEnv,
    players: Sequence[Player],
    seed: int,
    *,
    out_dir: str | os.PathLike[str] | None = None,
    meta: Mapping[str, Any] | None = None,
    progress: bool = False,
    on_step: Callable[[CoCreationEnv], None] | None = None,
) -> Trajectory:
    """Run one session until the env truncates it; return its trajectory.

    Everything random is spawned from ``seed``: the env's reset and each
    player's generator. The loop never asks who sits in a seat. If a player
    or the env raises, the rows recorded so far are kept on disk (the sidecar
    says ``"aborted"``) and the error propagates.

    Args:
        env: The environment (it is reset here).
        players: The players of ``seat_0`` and ``seat_1``.
        seed: The session's seed.
        out_dir: Directory to write the trajectory to, or None for memory only.
        meta: Extra sidecar content (e.g. the scenario). The sidecar always
            records the seed, package versions, every env parameter and each
            player's class and parameters.
        progress: Show a progress bar on stderr.
        on_step: Called with the env after the reset and after every step
            (e.g. to render video frames).
    """
    env_seed, *seat_seeds = spawn_seeds(seed)
    step = 0
    fields = [tuple(getattr(p, "info_fields", ())) for p in players]
    hz = env.world.config.control_hz
    recorded = {
        **(meta or {}),
        "seed": seed,
        "versions": versions(),
        "env": env_parameters(env),
        "players": [player_parameters(p) for p in players],
    }
    writer = TrajectoryWriter(recorded, fields, out_dir, flush_every=hz)
    bar = _progress_bar(env.max_cycles) if progress else None
    start = time.perf_counter()
    # One BLAS thread: the agent's products are small, and a multithreaded
    # BLAS made them 10-20x slower on a loaded machine; sessions run in
    # parallel side by side instead (see sweep.py).
    limits = threadpool_limits(limits=1, user_api="blas")
    try:
        observations, infos = env.reset(seed=env_seed)
        for player, seat_seed in zip(players, seat_seeds, strict=True):
            player.reset(seat_seed)
        writer.append(0, env.state_now, None, ({}, {}), ())
        if on_step is not None:
            on_step(env)
        step = 0
        while env.agents:
            decisions = [p.act(observations[a]) for p, a in zip(players, AGENTS, strict=True)]
            actions = np.array([d.action for d in decisions], dtype=float)
            observations, _, _, _, infos = env.step(dict(zip(AGENTS, actions, strict=True)))
            step += 1
            events = infos[AGENTS[0]]["events"]
            t_s = infos[AGENTS[0]]["t_s"]
            for seat, (player, agent) in enumerate(zip(players, AGENTS, strict=True)):
                player.observe(Step(t_s, seat, observations[agent], events))
            writer.append(step, env.state_now, actions, [d.info for d in decisions], events)
            if on_step is not None:
                on_step(env)
            if bar is not None:
                bar.update(1)
    except BaseException as exc:
        writer.abort(f"{type(exc).__name__}: {exc}")
        raise
    finally:
        limits.restore_original_limits()
        if bar is not None:
            bar.close()
    return writer.close(wall_s=time.perf_counter() - start, steps=step)


def _progress_bar(total: int) -> Any:
    from tqdm import tqdm

    return tqdm(total=total, unit="step", leave=False, dynamic_ncols=True)

"""Session throughput and where a session's wall time goes.

Runs whole sessions as ``cocreate run`` does (the scenario's env and
players, :func:`cocreate_ma.session.run_session` writing the trajectory to a
run directory, the decision snapshots beside it), on one BLAS thread, and
splits the wall time into disjoint parts, each timed around its calls:

- ``physics``: inside pybullet's ``stepSimulation``;
- ``env``: the rest of ``CoCreationEnv.step`` (control, state reads, events,
  observations);
- ``agent`` / ``partner``: the players' ``act`` and ``observe`` (a seat holds
  the agent when its player comes from :mod:`cocreate_ma.agent`);
- ``record``: the trajectory writer (building rows, part files, the final
  file, sidecar);
- ``decisions``: the decision snapshots ``cocreate run`` keeps beside it
  (:class:`~cocreate_ma.record.decisions.DecisionRecorder`, asking the agent for
  its snapshot after every step);
- ``other``: the rest (the loop itself, reset, provenance, timers).

The first JSON line times the trivial scene in the same process: one sphere
of the ball's radius and mass resting on a static box, stepped at the
world's physics rate with pybullet's default settings (``resting_sphere_us``
per step, the median of blocks of steps). Each further line names its
``scenario`` and gives ``sim_s_per_wall_s``, the ``*_share`` of each part
(they sum to 1; ``record_includes`` says what ``record`` is),
``env_overhead_ratio`` (env step time over the physics inside it: the cost
of the env relative to the bare steps it wraps), ``env_own_to_physics``
(the env's own work, its step time less that physics, over the physics:
the issue's "env's own work per control step against the physics time in
it"), ``physics_us_per_substep``
and ``substep_ratio``: that substep cost over the resting sphere's.

By default the two sessions of :data:`SESSIONS` run at their durations and
then every other bundled scenario at its own; ``--quick`` runs the two for
a few seconds (a test).

Usage::

    python benchmarks/session.py [--quick] [--repeats 1] [--seed 0] [--scenario NAME ...]
"""

from __future__ import annotations

import argparse
import functools
import json
import os
import statistics
import sys
import tempfile
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

# One core, one BLAS thread, before numpy loads (run_session limits BLAS too).
for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

# pyarrow imports pandas on its first conversion, whoever asks first: a
# one-off cost of the process (a sweep's worker pays it once for all its
# sessions), paid here before the clocks start so it is not one session's record.
import pandas  # noqa: E402, F401

from cocreate_ma import fpenv, scenario  # noqa: E402
from cocreate_ma.record.decisions import DecisionRecorder  # noqa: E402
from cocreate_ma.record.writer import TrajectoryWriter  # noqa: E402
from cocreate_ma.session import SessionOptions, run_session  # noqa: E402

#: (scenario, simulated seconds) of the issue's targets: a 3-minute agent +
#: partner session and a 14-minute session of two agents.
SESSIONS = (("paper_condition_2", 180.0), ("robot_robot", 840.0))
QUICK_S = 4.0
PARTS = ("physics", "env", "agent", "partner", "record", "decisions", "other")
RECORD_INCLUDES = "the trajectory writer: building rows, part files, the final file, the sidecar"


def resting_sphere_us(steps: int = 2000, blocks: int = 5) -> float:
    """Median µs per step of one ball-sized sphere resting on a static box (pybullet defaults)."""
    import pybullet

    from cocreate_ma.world.config import WorldConfig

    config = WorldConfig()
    cid = pybullet.connect(pybullet.DIRECT)
    try:
        pybullet.setGravity(0, 0, -9.81, physicsClientId=cid)
        pybullet.setTimeStep(1.0 / config.physics_hz, physicsClientId=cid)
        box = pybullet.createCollisionShape(
            pybullet.GEOM_BOX, halfExtents=[1.0, 1.0, 0.05], physicsClientId=cid
        )
        pybullet.createMultiBody(0, box, basePosition=[0, 0, -0.05], physicsClientId=cid)
        sphere = pybullet.createCollisionShape(
            pybullet.GEOM_SPHERE, radius=config.ball_radius_m, physicsClientId=cid
        )
        pybullet.createMultiBody(
            config.ball_mass_kg,
            sphere,
            basePosition=[0, 0, config.ball_radius_m],
            physicsClientId=cid,
        )
        step = functools.partial(pybullet.stepSimulation, physicsClientId=cid)
        for _ in range(config.physics_hz):  # settle: it rests, in contact, from here on
            step()
        per_block = []
        for _ in range(blocks):
            t0 = time.perf_counter()
            for _ in range(steps):
                step()
            per_block.append((time.perf_counter() - t0) / steps * 1e6)
        return statistics.median(per_block)
    finally:
        pybullet.disconnect(physicsClientId=cid)


class _Clock:
    """Accumulates wall time per part; nested calls count once (outermost)."""

    def __init__(self) -> None:
        self.total = dict.fromkeys(PARTS, 0.0)
        self._depth = 0

    def wrap(self, part: str, func: Callable[..., Any]) -> Callable[..., Any]:
        total = self.total

        def timed(*args: Any, **kwargs: Any) -> Any:
            if self._depth:
                return func(*args, **kwargs)
            self._depth += 1
            t0 = time.perf_counter()
            try:
                return func(*args, **kwargs)
            finally:
                total[part] += time.perf_counter() - t0
                self._depth -= 1

        return timed


@contextmanager
def _timed_writer(clock: _Clock) -> Iterator[None]:
    """Time every TrajectoryWriter method run_session calls, on the class."""
    names = ("__init__", "append", "recorded_row", "close", "abort")
    saved = {n: TrajectoryWriter.__dict__[n] for n in names}
    try:
        for n in names:
            setattr(TrajectoryWriter, n, clock.wrap("record", saved[n]))
        yield
    finally:
        for n, f in saved.items():
            setattr(TrajectoryWriter, n, f)


def measure(
    name: str, duration_s: float, seed: int = 0, sphere_us: float | None = None
) -> dict[str, Any]:
    """Run one session of scenario ``name``; its throughput and time shares.

    ``sphere_us``: the resting sphere's µs per step, for ``substep_ratio``.
    """
    spec = scenario.load(name)
    env = spec.make_env(duration_s=duration_s)
    players = spec.make_players()
    clock = _Clock()
    roles = []
    for player in players:
        role = "agent" if type(player).__module__.startswith("cocreate_ma.agent") else "partner"
        roles.append(role)
        # Instance attributes: run_session calls these, provenance ignores callables.
        player.act = clock.wrap(role, player.act)  # type: ignore[method-assign]
        player.observe = clock.wrap(role, player.observe)  # type: ignore[method-assign]
    client = env.world.client
    raw_step = getattr(client, "stepSimulation")  # noqa: B009 - the cached bound function
    physics = [0.0]
    substeps = [0]

    def timed_substep() -> Any:
        t0 = time.perf_counter()
        out = raw_step()
        physics[0] += time.perf_counter() - t0
        substeps[0] += 1
        return out

    setattr(client, "stepSimulation", timed_substep)  # noqa: B010 - the cached bound function
    env_step = env.step
    env_time = [0.0]

    def timed_env_step(actions: Any) -> Any:
        t0 = time.perf_counter()
        try:
            return env_step(actions)
        finally:
            env_time[0] += time.perf_counter() - t0

    env.step = timed_env_step  # type: ignore[method-assign]
    with tempfile.TemporaryDirectory() as tmp, _timed_writer(clock):
        out = Path(tmp) / "run"
        recorder = DecisionRecorder(players, out)
        on_step = clock.wrap("decisions", recorder)
        t0 = time.perf_counter()
        run_session(env, players, seed, SessionOptions(out_dir=out, on_step=on_step))
        clock.wrap("decisions", recorder.close)()
        wall = time.perf_counter() - t0
    env.close()
    clock.total["physics"] = physics[0]
    clock.total["env"] = env_time[0] - physics[0]
    clock.total["other"] = wall - sum(v for k, v in clock.total.items() if k != "other")
    row: dict[str, Any] = {
        "scenario": name,
        "seats": roles,
        "sim_s": duration_s,
        "seed": seed,
        "wall_s": wall,
        "sim_s_per_wall_s": duration_s / wall,
    }
    row |= {f"{k}_share": v / wall for k, v in clock.total.items()}
    row["record_includes"] = RECORD_INCLUDES
    row["env_overhead_ratio"] = env_time[0] / physics[0]
    row["env_own_to_physics"] = (env_time[0] - physics[0]) / physics[0]
    row["physics_us_per_substep"] = physics[0] / substeps[0] * 1e6
    if sphere_us is not None:
        row["substep_ratio"] = row["physics_us_per_substep"] / sphere_us
    return row


def main(argv: list[str] | None = None) -> None:
    """Run the sessions and print one JSON line each (and medians with --repeats)."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help=f"{QUICK_S:g} s sessions (a test)")
    parser.add_argument("--repeats", type=int, default=1)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--scenario", action="append", help="only these scenarios")
    args = parser.parse_args(argv)
    sphere_us = resting_sphere_us(steps=200 if args.quick else 2000)
    print(json.dumps({"scene": "resting_sphere", "resting_sphere_us": sphere_us}), flush=True)
    sessions = list(SESSIONS)
    if not args.quick:
        named = {n for n, _ in SESSIONS}
        sessions += [(n, scenario.load(n).duration_s) for n in scenario.bundled() if n not in named]
    for name, duration in sessions:
        if args.scenario and name not in args.scenario:
            continue
        rows = []
        for i in range(args.repeats):
            row = measure(name, QUICK_S if args.quick else duration, args.seed + i, sphere_us)
            rows.append(row)
            print(json.dumps(row), flush=True)
        if args.repeats > 1:
            numeric = [k for k, v in rows[0].items() if isinstance(v, float)]
            median = {k: statistics.median(r[k] for r in rows) for k in numeric}
            print(json.dumps({"scenario": name, "summary": "median", "n": len(rows), **median}))
    sys.stdout.flush()


if __name__ == "__main__":
    fpenv.ensure_canonical()  # the C maths `cocreate run` has
    main()

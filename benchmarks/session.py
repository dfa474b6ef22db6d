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

Each JSON line names its ``scenario`` and gives ``sim_s_per_wall_s``, the
``*_share`` of each part (they sum to 1), ``env_overhead_ratio`` (env step
time over the physics inside it: the cost of the env relative to the bare
steps it wraps), and ``physics_us_per_substep``.

Usage::

    python benchmarks/session.py [--quick] [--repeats 1] [--seed 0]
"""

from __future__ import annotations

import argparse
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


def measure(name: str, duration_s: float, seed: int = 0) -> dict[str, Any]:
    """Run one session of scenario ``name``; its throughput and time shares."""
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
    row["env_overhead_ratio"] = env_time[0] / physics[0]
    row["physics_us_per_substep"] = physics[0] / substeps[0] * 1e6
    return row


def main(argv: list[str] | None = None) -> None:
    """Run the sessions and print one JSON line each (and medians with --repeats)."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help=f"{QUICK_S:g} s sessions (a test)")
    parser.add_argument("--repeats", type=int, default=1)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--scenario", action="append", help="only these scenarios")
    args = parser.parse_args(argv)
    for name, duration in SESSIONS:
        if args.scenario and name not in args.scenario:
            continue
        rows = []
        for i in range(args.repeats):
            row = measure(name, QUICK_S if args.quick else duration, args.seed + i)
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

"""Env steps per second against the bare pybullet stepping they wrap.

Runs random-action episodes (a new random target per seat every second, as
the co-creation agent acts) and measures, in the same run and on the same
physical states:

- ``env_steps_per_s`` and ``sim_s_per_wall_s`` of ``CoCreationEnv.step``;
- ``physics_share``: the part of that time spent inside ``stepSimulation``
  (timed around each call), so ``overhead_ratio = total / physics`` is the
  cost of the env relative to the bare stepping it wraps (target <= 1.5);
- ``bare_sim_s_per_wall_s``: the same world stepped bare (no control, no
  state, no observations), for reference.

Prints one JSON line per repeat and a summary line with medians.

Usage: ``python benchmarks/env_step.py [--seconds 60] [--repeats 5]``
"""

from __future__ import annotations

import argparse
import json
import statistics
import time
from typing import Any

import numpy as np

import cocreate_ma


def measure(sim_seconds: float, seed: int) -> dict[str, Any]:
    """One episode of ``sim_seconds``; timings of env and physics."""
    env = cocreate_ma.parallel_env(duration_s=sim_seconds)
    env.reset(seed=seed)
    client = env.world.client
    raw_step = getattr(client, "stepSimulation")  # noqa: B009 - the cached bound function
    physics = [0.0]

    def timed_step() -> Any:
        t0 = time.perf_counter()
        out = raw_step()
        physics[0] += time.perf_counter() - t0
        return out

    setattr(client, "stepSimulation", timed_step)  # noqa: B010
    rng = np.random.default_rng(seed)
    hz = env.world.config.control_hz
    steps = 0
    actions: dict[str, np.ndarray] = {}
    t0 = time.perf_counter()
    while env.agents:
        if steps % hz == 0:
            actions = {a: rng.uniform(0, 1, 3).astype(np.float32) for a in env.agents}
        env.step(actions)
        steps += 1
    total = time.perf_counter() - t0
    setattr(client, "stepSimulation", raw_step)  # noqa: B010
    n_physics = steps * env.world.config.substeps
    t0 = time.perf_counter()
    for _ in range(n_physics):
        raw_step()
    bare = time.perf_counter() - t0
    env.close()
    return {
        "sim_s": sim_seconds,
        "env_steps": steps,
        "env_steps_per_s": steps / total,
        "sim_s_per_wall_s": sim_seconds / total,
        "wall_s_per_sim_minute": total / sim_seconds * 60,
        "physics_share": physics[0] / total,
        "overhead_ratio": total / physics[0],
        "bare_sim_s_per_wall_s": sim_seconds / bare,
    }


def main() -> None:
    """Run the benchmark and print JSON lines."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=60.0, help="simulated seconds per run")
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args()
    rows = []
    for i in range(args.repeats):
        row = measure(args.seconds, seed=i)
        rows.append(row)
        print(json.dumps({"repeat": i, **row}))
    summary = {
        key: statistics.median(r[key] for r in rows)
        for key in (
            "env_steps_per_s",
            "sim_s_per_wall_s",
            "wall_s_per_sim_minute",
            "overhead_ratio",
            "bare_sim_s_per_wall_s",
        )
    }
    print(json.dumps({"summary": "median", "repeats": args.repeats, **summary}))


if __name__ == "__main__":
    main()

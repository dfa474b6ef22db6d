"""Memory and speed of one long session, written to disk as `cocreate run` writes it.

Usage::

    python benchmarks/long_session.py [SCENARIO] [--minutes 60] [--out DIR]

Prints, for each simulated minute, the process's resident memory (VmRSS),
its peak so far (VmHWM), the wall and process CPU seconds that minute took
(CPU time is the steadier of the two on a shared machine), the samples each
co-creation agent's memories hold (``seat:rule=N``, the last column), and at
the end the trajectory's size on disk. Linux only (reads /proc/self/status).
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path
from typing import Any

from cocreate_ma import fpenv, scenario
from cocreate_ma.agent import CoCreationAgent
from cocreate_ma.session import SessionOptions, run_session


def _status_mib(field: str) -> float:
    for line in Path("/proc/self/status").read_text().splitlines():
        if line.startswith(field + ":"):
            return int(line.split()[1]) / 1024
    raise KeyError(field)


def main() -> None:
    """Run the session and print the table."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("scenario", nargs="?", default="ball_passing")
    parser.add_argument("--minutes", type=float, default=60.0)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--out", type=Path, help="run directory (default: a temporary one)")
    args = parser.parse_args()
    spec = scenario.load(args.scenario)
    env = spec.make_env(duration_s=args.minutes * 60)
    players = spec.make_players()
    agents = [(s, p) for s, p in enumerate(players) if isinstance(p, CoCreationAgent)]
    per_minute = 60 * env.world.config.control_hz
    calls = [0]
    last = [time.perf_counter(), time.process_time()]
    print("sim_min  rss_mib  peak_mib  wall_s_this_min  cpu_s_this_min  samples", flush=True)

    def sample(_: Any) -> None:
        calls[0] += 1
        if (calls[0] - 1) % per_minute == 0 and calls[0] > 1:
            now, cpu = time.perf_counter(), time.process_time()
            minute = (calls[0] - 1) // per_minute
            rss, peak = _status_mib("VmRSS"), _status_mib("VmHWM")
            held = " ".join(
                f"{s}:{rule.spec.name}={len(rule.memory)}"
                for s, agent in agents
                for rule in agent._rules
            )
            print(
                f"{minute:7d}  {rss:7.1f}  {peak:8.1f}  {now - last[0]:15.2f}"
                f"  {cpu - last[1]:14.2f}  {held}",
                flush=True,
            )
            last[:] = [now, cpu]

    with tempfile.TemporaryDirectory() as tmp:
        out = args.out or Path(tmp) / "run"
        start = time.perf_counter()
        run_session(env, players, args.seed, SessionOptions(out_dir=out, on_step=sample))
        env.close()
        size = sum(p.stat().st_size for p in out.iterdir() if p.is_file())
        print(
            f"done: {time.perf_counter() - start:.0f} s wall, trajectory {size / 1e6:.1f} MB, "
            f"peak {_status_mib('VmHWM'):.1f} MiB (after compaction and loading it back)"
        )


if __name__ == "__main__":
    fpenv.ensure_canonical()  # the C maths `cocreate run` has
    main()

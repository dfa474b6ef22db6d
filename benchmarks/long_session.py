"""What one long session costs, minute by minute, against what its memory reads cost.

Usage::

    python benchmarks/long_session.py [SCENARIO] [--minutes 60] [--every 10] [--out DIR]

Runs the session as ``cocreate run`` writes it and prints a row for the
first simulated minute and every ``--every``-th, with these columns:

- ``sim_min``: the simulated minute (1 = the first);
- ``cpu_s_this_min``: the process CPU seconds that minute took (the
  steadier clock on a shared machine; ``wall_s_this_min`` beside it);
- ``agent_cpu_s_this_min``: the CPU seconds of the co-creation agents'
  ``act`` and ``observe`` in it;
- ``gram_reads_this_min``: the reads of an N x N response Gram in it: each
  ``evaluate`` (a decision's pass) and ``evaluate_action`` (an
  observation's) of an agent's joint memory reads its Gram once;
- ``gram_passes_this_min``: how many of those passed over the Gram (an
  ``evaluate_action`` at the context of the memory's last ``evaluate``,
  with no sample added since, reads that evaluate's values instead);
- ``floor_s_this_min``: those reads at the memory floor: for each, the
  time numpy's ``G @ v`` takes over a float64 matrix of that memory's N,
  timed at the start of the run (N = 500, 1 000, ..., 5 000; the least of
  15 calls) and interpolated in N²;
- ``rss_mib`` and ``peak_mib``: the process's resident memory (VmRSS) and
  its peak so far (VmHWM, reset after the floor's matrices are freed);
- ``samples``: what each agent's memories hold (``seat:rule=N``).

At the end: the trajectory's size on disk and the peak. Linux only (reads
/proc/self/status).
"""

from __future__ import annotations

import argparse
import contextlib
import tempfile
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from cocreate_ma import fpenv, scenario
from cocreate_ma.agent import CoCreationAgent
from cocreate_ma.session import SessionOptions, run_session

#: Memory sizes at which the floor is timed (it is interpolated in N² between).
FLOOR_SIZES = (500, 1000, 1500, 2000, 2500, 3000, 3500, 4000, 4500, 5000)


def _status_mib(field: str) -> float:
    for line in Path("/proc/self/status").read_text().splitlines():
        if line.startswith(field + ":"):
            return int(line.split()[1]) / 1024
    raise KeyError(field)


def floor_table(sizes: tuple[int, ...] = FLOOR_SIZES, reps: int = 15) -> dict[int, float]:
    """N -> least seconds of numpy's ``G @ v`` over one float64 N x N matrix, of ``reps``.

    The least, not the median: on a shared machine the median carries the
    other processes' load, which the agent's own time then does not have to
    beat (the floor is the read alone).
    """
    from threadpoolctl import threadpool_limits

    rng = np.random.default_rng(0)
    out = {}
    with threadpool_limits(1):
        for n in sizes:
            g, v = rng.random((n, n)), rng.random(n)
            g @ v  # first touch of the pages, outside the clock
            times = []
            for _ in range(reps):
                t0 = time.perf_counter()
                g @ v
                times.append(time.perf_counter() - t0)
            out[n] = float(np.min(times))
    return out


def reset_peak() -> None:
    """Reset VmHWM to the current RSS (``clear_refs`` 5), so freed matrices do not count."""
    with contextlib.suppress(OSError):
        Path("/proc/self/clear_refs").write_text("5")


def floor_s(table: dict[int, float], n: int) -> float:
    """The floor of one read at memory size ``n``, interpolated in N² (0 for n = 0)."""
    sizes = sorted(table)
    x = [0.0] + [float(s * s) for s in sizes]
    y = [0.0] + [table[s] for s in sizes]
    return float(np.interp(float(n * n), x, y, right=y[-1] * n * n / x[-1]))


class _Meter:
    """Per-minute counters: the agents' CPU seconds and their Gram reads at the floor."""

    def __init__(self, table: dict[int, float]) -> None:
        self.table = table
        self.agent_cpu = 0.0
        self.reads = 0
        self.passes = 0
        self.floor = 0.0

    def timed(self, func: Callable[..., Any]) -> Callable[..., Any]:
        def wrapped(*args: Any, **kwargs: Any) -> Any:
            c0 = time.process_time()
            try:
                return func(*args, **kwargs)
            finally:
                self.agent_cpu += time.process_time() - c0

        return wrapped

    def counted(self, memory: Any, func: Callable[..., Any]) -> Callable[..., Any]:
        def wrapped(*args: Any, **kwargs: Any) -> Any:
            self.reads += 1
            self.floor += floor_s(self.table, len(memory))
            return func(*args, **kwargs)

        return wrapped

    def passed(self, func: Callable[..., Any]) -> Callable[..., Any]:
        def wrapped(*args: Any, **kwargs: Any) -> Any:
            self.passes += 1
            return func(*args, **kwargs)

        return wrapped

    def take(self) -> tuple[float, int, int, float]:
        out = (self.agent_cpu, self.reads, self.passes, self.floor)
        self.agent_cpu, self.reads, self.passes, self.floor = 0.0, 0, 0, 0.0
        return out


def _counting_reset(agent: CoCreationAgent, meter: _Meter) -> Callable[..., None]:
    """The agent's reset, after which its joint memories' Gram reads are counted.

    A reset builds the memories anew, so they are wrapped after it.
    """
    reset = agent.reset

    def wrapped(*args: Any, **kwargs: Any) -> None:
        reset(*args, **kwargs)
        for rule in agent._rules:
            memory = rule.memory
            if memory.config.variant == "joint":  # the variant that reads a dense Gram
                memory.evaluate = meter.counted(memory, memory.evaluate)  # type: ignore[method-assign]
                memory.evaluate_action = meter.counted(memory, memory.evaluate_action)  # type: ignore[method-assign]
                memory._evaluate = meter.passed(memory._evaluate)  # type: ignore[attr-defined]

    return wrapped


def main(argv: list[str] | None = None) -> None:
    """Run the session and print the table."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("scenario", nargs="?", default="paper_condition_2")
    parser.add_argument("--minutes", type=float, default=60.0)
    parser.add_argument("--every", type=int, default=10, help="a row every this many minutes")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--out", type=Path, help="run directory (default: a temporary one)")
    args = parser.parse_args(argv)
    meter = _Meter(floor_table())
    reset_peak()
    spec = scenario.load(args.scenario)
    env = spec.make_env(duration_s=args.minutes * 60)
    players = spec.make_players()
    agents = [(s, p) for s, p in enumerate(players) if isinstance(p, CoCreationAgent)]
    for _, agent in agents:
        # Instance attributes: the session calls these, provenance ignores callables.
        agent.act = meter.timed(agent.act)  # type: ignore[method-assign]
        agent.observe = meter.timed(agent.observe)  # type: ignore[method-assign]
        agent.reset = _counting_reset(agent, meter)  # type: ignore[method-assign]
    per_minute = 60 * env.world.config.control_hz
    calls = [0]
    last = [time.perf_counter(), time.process_time()]
    print(
        "sim_min  cpu_s_this_min  agent_cpu_s_this_min  gram_reads_this_min  floor_s_this_min"
        "  rss_mib  peak_mib  wall_s_this_min  gram_passes_this_min  samples",
        flush=True,
    )

    def sample(_: Any) -> None:
        calls[0] += 1
        if calls[0] % per_minute:
            return
        now, cpu = time.perf_counter(), time.process_time()
        minute = calls[0] // per_minute
        agent_cpu, reads, passes, floor = meter.take()
        if minute == 1 or minute % args.every == 0:
            held = " ".join(
                f"{s}:{rule.spec.name}={len(rule.memory)}"
                for s, agent in agents
                for rule in agent._rules
            )
            print(
                f"{minute:7d}  {cpu - last[1]:14.2f}  {agent_cpu:20.2f}  {reads:19d}"
                f"  {floor:16.3f}  {_status_mib('VmRSS'):7.1f}  {_status_mib('VmHWM'):8.1f}"
                f"  {now - last[0]:15.2f}  {passes:20d}  {held}",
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

"""``python -m cocreate_ma``: a short random-action session, a rendered frame.

A smoke run for a fresh install: both seats pick a random target posture
every second, the session runs for ``--seconds`` simulated seconds, and the
command prints the count of each event kind and saves the last frame.
"""

from __future__ import annotations

import argparse
import collections
import os
import sys
import time
import zlib
from pathlib import Path

import numpy as np

import cocreate_ma


def write_png(path: str | os.PathLike[str], rgb: np.ndarray) -> None:
    """Write an RGB uint8 image as PNG with the standard library only."""
    path = Path(path)
    height, width, _ = rgb.shape
    raw = b"".join(b"\x00" + rgb[row].tobytes() for row in range(height))

    def chunk(tag: bytes, data: bytes) -> bytes:
        body = tag + data
        return len(data).to_bytes(4, "big") + body + zlib.crc32(body).to_bytes(4, "big")

    header = width.to_bytes(4, "big") + height.to_bytes(4, "big") + bytes([8, 2, 0, 0, 0])
    path.write_bytes(
        b"\x89PNG\r\n\x1a\n"
        + chunk(b"IHDR", header)
        + chunk(b"IDAT", zlib.compress(raw, 6))
        + chunk(b"IEND", b"")
    )


def main(argv: list[str] | None = None) -> int:
    """Run the smoke session; return the exit code."""
    parser = argparse.ArgumentParser(prog="python -m cocreate_ma", description=__doc__)
    parser.add_argument("--seconds", type=float, default=10.0, help="simulated seconds")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--frame", type=Path, default=Path("frame.png"), help="PNG to write")
    args = parser.parse_args(argv)
    if args.seconds <= 0:
        parser.error(f"--seconds must be positive, got {args.seconds}")
    env = cocreate_ma.parallel_env(render_mode="rgb_array", duration_s=args.seconds)
    rng = np.random.default_rng(args.seed)
    env.reset(seed=args.seed)
    counts: collections.Counter[str] = collections.Counter()
    actions: dict[str, np.ndarray] = {}
    start = time.perf_counter()
    step = 0
    while env.agents:
        if step % env.world.config.control_hz == 0:
            actions = {agent: rng.uniform(0, 1, 3) for agent in env.agents}
        _, _, _, _, infos = env.step(actions)
        counts.update(event.kind for event in infos["seat_0"]["events"])
        step += 1
    wall = time.perf_counter() - start
    frame = env.render()
    assert frame is not None
    write_png(args.frame, frame)
    env.close()
    print(f"{args.seconds:g} simulated s in {wall:.2f} wall s ({step} steps)")
    print("events: " + ", ".join(f"{k} {n}" for k, n in sorted(counts.items())))
    print(f"last frame: {args.frame}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

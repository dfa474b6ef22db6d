"""What a run reports: its first counts, its games as a table, its video."""

from __future__ import annotations

import collections
from collections.abc import Sequence
from pathlib import Path
from typing import Any


def catalogue_table(catalogue: Any) -> str:
    """A plain-text table of detections, new candidates and skipped detector plugins."""
    lines = []
    if catalogue.detections:
        lines.append("game           initiator  start_s   end_s  cycles  reciprocated")
        for d in catalogue.detections:
            lines.append(
                f"{d.game:<14} seat_{d.initiator:<5} {d.start_s:8.1f} {d.end_s:7.1f} "
                f"{d.n_cycles:7d}  {'yes' if d.reciprocated else 'no'}"
            )
    else:
        lines.append("games: none detected")
    new = [c for c in catalogue.candidates if c.matches is None]
    known = len(catalogue.candidates) - len(new)
    if new:
        lines.append(f"candidate new games ({len(new)}; {known} more match named games):")
        for c in new:
            lines.append(f"  x{c.count} (chance {c.null_mean:.1f}): " + " ".join(c.tokens))
    # A detector plugin that failed to load: its game was not looked for (one line each).
    lines += [f"skipped: {line}" for line in getattr(catalogue, "skipped", ())]
    return "\n".join(lines)


def summarize(trajectory: Any) -> dict[str, Any]:
    """Counts a researcher looks at first."""
    events = trajectory.events
    counts = collections.Counter(e.kind for e in events)
    grasps = collections.Counter(e.seat for e in events if e.kind == "grasp")
    run = trajectory.meta.get("run", {})
    return {
        "seed": trajectory.meta.get("seed"),
        "steps": len(trajectory) - 1,
        "sim_s": float(trajectory.column("t_s")[-1]),
        "wall_s": float(run.get("wall_s", 0.0)),
        "events": dict(sorted(counts.items())),
        "grasps_by_seat": {f"seat_{k}": v for k, v in sorted(grasps.items())},
    }


def write_video(path: Path, frames: Sequence[Any], fps: int) -> None:
    """Write frames as an animated GIF (or MP4 if ``path`` ends in .mp4)."""
    import imageio.v3 as iio

    if not frames:
        return
    if path.suffix == ".gif":
        iio.imwrite(path, list(frames), duration=1000 / fps, loop=0)
    else:
        iio.imwrite(path, list(frames), fps=fps)

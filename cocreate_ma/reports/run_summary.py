"""What a run reports: its first counts and games (``summary.json``), a table, its video."""

from __future__ import annotations

import collections
import json
import os
from collections.abc import Iterable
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


def write_summary(
    trajectory: Any, run_dir: str | os.PathLike[str], **extra: Any
) -> tuple[dict[str, Any], Any]:
    """Detect the games and write ``summary.json`` (strict JSON) into ``run_dir``.

    Args:
        trajectory: The session's record.
        run_dir: The run directory.
        **extra: Further keys (e.g. ``status``), after the package version.

    Returns:
        The summary (:func:`summarize`, the version, ``extra``, the games) and
        the catalogue of games.
    """
    from cocreate_ma import __version__, games
    from cocreate_ma.record.trajectory import strict_value

    catalogue = games.detect(trajectory)
    summary = {**summarize(trajectory), "cocreate_ma": __version__, **extra}
    summary["games"] = catalogue.as_dict()
    text = json.dumps(strict_value(summary), indent=2, allow_nan=False)
    (Path(run_dir) / "summary.json").write_text(text + "\n")
    return summary, catalogue


class GifStream:
    """An animated GIF written frame by frame: memory stays flat however long.

    Every frame is mapped to one fixed 256-colour palette
    (:func:`cocreate_ma.world.render.palette`), so all frames share the global
    colour table, and only the rectangle that changed since the previous
    frame is stored. Pillow encodes each frame; nothing is kept but the
    previous frame.

    Args:
        path: The file to write.
        fps: Frames per second (GIF delays are in 1/100 s, so it is rounded).
    """

    def __init__(self, path: Path, fps: float) -> None:
        from PIL import Image

        from cocreate_ma.world.render import palette

        self._pal = Image.new("P", (1, 1))
        self._pal.putpalette([c for rgb in palette() for c in rgb])
        self._delay_ms = max(20, round(1000 / fps / 10) * 10)
        self._file = path.open("wb")
        self._previous: Any = None
        self.frames = 0

    def append(self, frame: Any) -> None:
        """Add one RGB frame (uint8, shape (height, width, 3))."""
        import numpy as np
        from PIL import GifImagePlugin, Image

        image = Image.fromarray(np.ascontiguousarray(frame[:, :, :3]), "RGB")
        indexed = image.quantize(palette=self._pal, dither=Image.Dither.NONE)
        pixels = np.asarray(indexed)
        if self._previous is None:
            header, _ = GifImagePlugin.getheader(indexed, self._pal.getpalette())
            self._file.write(b"".join(header))
            # NETSCAPE2.0 extension: loop forever.
            self._file.write(b"!\xff\x0bNETSCAPE2.0\x03\x01\x00\x00\x00")
            box = (0, 0, pixels.shape[1], pixels.shape[0])
        else:
            if pixels.shape != self._previous.shape:
                raise ValueError(
                    f"frame size changed from {self._previous.shape} to {pixels.shape}"
                )
            changed = np.argwhere(pixels != self._previous)
            if len(changed):
                (y0, x0), (y1, x1) = changed.min(axis=0), changed.max(axis=0) + 1
                box = (int(x0), int(y0), int(x1), int(y1))
            else:  # an unchanged frame still takes its time: one pixel
                box = (0, 0, 1, 1)
        part = indexed.crop(box)
        part.putpalette(self._pal.getpalette() or [])
        # Disposal 1: keep the frame, the next rectangle is drawn over it.
        data = GifImagePlugin.getdata(part, (box[0], box[1]), duration=self._delay_ms, disposal=1)
        self._file.write(b"".join(data))
        self._previous = pixels
        self.frames += 1

    def close(self) -> None:
        """Finish the file (the GIF trailer)."""
        if not self._file.closed:
            self._file.write(b";")
            self._file.close()


def write_video(
    path: Path,
    frames: Iterable[Any],
    fps: float,
    *,
    total: int | None = None,
    progress: bool = False,
) -> int:
    """Stream frames to an animated GIF, or an MP4 if ``path`` ends in .mp4.

    Frames are consumed one at a time and written at once, so ``frames`` can
    be a generator and memory stays flat whatever the length. MP4 needs
    imageio-ffmpeg (``pip install 'cocreate_ma[video]'``).

    Args:
        path: The file to write (``.gif`` or ``.mp4``).
        frames: RGB uint8 frames, all of one size.
        fps: Frames per second.
        total: Number of frames, for the progress bar.
        progress: Show a progress bar on stderr.

    Returns:
        The number of frames written.
    """
    path = Path(path)
    if path.suffix.lower() not in (".gif", ".mp4"):
        raise ValueError(f"video must be .gif or .mp4, got {path.name}")
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=total, unit="frame", desc=path.name, leave=False, dynamic_ncols=True)
    writer: Any
    if path.suffix.lower() == ".gif":
        writer = GifStream(path, fps)
        add = writer.append
    else:
        writer = _mp4_writer(path, fps)
        add = writer.append_data
    count = 0
    try:
        for frame in frames:
            add(frame)
            count += 1
            if bar is not None:
                bar.update(1)
    finally:
        writer.close()
        if bar is not None:
            bar.close()
    return count


def _mp4_writer(path: Path, fps: float) -> Any:
    try:
        import imageio_ffmpeg  # noqa: F401 - only to fail early with a clear message
    except ImportError as exc:
        raise RuntimeError(
            "MP4 video needs imageio-ffmpeg: pip install 'cocreate_ma[video]' (or write a .gif)"
        ) from exc
    import imageio.v2 as iio

    # yuv420p needs even sides only: macro_block_size 2 keeps 640 x 360 and 320 x 180
    # as they are (the default, 16, would pad them).
    return iio.get_writer(
        path, format="FFMPEG", mode="I", fps=fps, codec="libx264", macro_block_size=2
    )

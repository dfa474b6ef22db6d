"""Resuming an interrupted trajectory: which records continue, and the replayed rows' check.

A record continues when it was interrupted (a sidecar and a parts folder, no
final file), no live process still writes it, this package reads its format,
the same version of cocreate_ma recorded it, and its sidecar describes the
same session (every key but :data:`~cocreate_ma.record.trajectory.RUN_KEYS`
is the same): :func:`recorded_parts`. The caller then re-runs the session
from its seed, and :class:`~cocreate_ma.record.writer.TrajectoryWriter`
compares each replayed row with the recorded one (:func:`replayed`) until
the recorded rows are used up.
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from cocreate_ma import __version__
from cocreate_ma.record.trajectory import (
    DATA_FILE,
    META_FILE,
    PARTS_DIR,
    RUN_KEYS,
    TrajectoryError,
    check_format,
    read_meta,
    row_info,
    sidecar_json,
    writer_alive,
)

_INFO_TEXT = {"seat0_info": 0, "seat1_info": 1}


def recorded_parts(d: Path, meta: Mapping[str, Any]) -> tuple[dict[str, Any], list[Path]]:
    """The sidecar and parts (oldest first) of the trajectory in ``d`` that ``meta`` continues.

    Files in the parts folder that are not parts (left mid-write by an older
    version) are removed.

    Raises:
        TrajectoryError: Nothing to resume in ``d``, it is still being
            written, or it was recorded in another format, by another
            version or with other parameters than ``meta``'s (one line).
    """
    if (d / DATA_FILE).exists():
        raise TrajectoryError(f"{d}: the session is complete; there is nothing to resume")
    if not (d / META_FILE).exists() or not (d / PARTS_DIR).is_dir():
        raise TrajectoryError(f"{d}: no interrupted trajectory to resume")
    old = read_meta(d / META_FILE)
    if old.get("status") == "running" and writer_alive(old):
        raise TrajectoryError(f"{d}: still being written by {old['run']}")
    check_format(old, d / META_FILE)
    made_by = (old.get("versions") or {}).get("cocreate_ma")
    if made_by is not None and made_by != __version__:
        raise TrajectoryError(
            f"{d}: recorded by cocreate_ma {made_by}, this is {__version__}, whose "
            "sessions differ: start it again with --force"
        )
    mine = json.loads(sidecar_json(meta))
    differ = sorted(k for k in {*old, *mine} if k not in RUN_KEYS and old.get(k) != mine.get(k))
    if differ:
        raise TrajectoryError(
            f"{d}: recorded with other {', '.join(differ)}; resume with the same "
            "scenario, seed and duration"
        )
    pending = sorted((d / PARTS_DIR).glob("part-*.parquet"))
    for stray in (d / PARTS_DIR).iterdir():
        if stray not in pending:  # left by an older version mid-write
            stray.unlink()
    return old, pending


def replayed(name: str, row: dict[str, Any], recorded: dict[str, Any]) -> bool:
    """Whether a replayed row's column ``name`` says what the recorded one does."""
    if name in _INFO_TEXT:
        # The info, not its text: an older writer kept every key in the
        # text, and a live seat's replayed info is read back from the record.
        seat = _INFO_TEXT[name]
        return _same(row_info(row, seat), row_info(recorded, seat))
    return _same(row[name], recorded.get(name))


def _same(a: Any, b: Any) -> bool:
    """Equality of row values with NaN equal to NaN."""
    if isinstance(a, float) and isinstance(b, float):
        return a == b or (math.isnan(a) and math.isnan(b))
    if isinstance(a, list) and isinstance(b, list):
        return len(a) == len(b) and all(_same(x, y) for x, y in zip(a, b, strict=True))
    if isinstance(a, dict) and isinstance(b, dict):
        return a.keys() == b.keys() and all(_same(a[k], b[k]) for k in a)
    return bool(a == b)

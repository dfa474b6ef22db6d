"""A one-line progress bar for studies: sessions done, failures, rate and ETA."""

from __future__ import annotations

import sys
import time
from collections.abc import Sequence


class Progress:
    """A one-line progress bar on stderr: done/total, failures, rate and ETA.

    The ETA weighs each remaining session by its simulated duration (a
    14-minute session counts as much as fourteen 1-minute ones); the rate
    shown is sessions per minute of wall time in this run.

    Args:
        weights: Each session's simulated seconds, in job order.
        done: The job indices already done before this run (a resume).
        quiet: Print nothing.
    """

    def __init__(
        self, weights: Sequence[float], done: Sequence[int] = (), quiet: bool = False
    ) -> None:
        self.weights = list(weights)
        self.total = len(self.weights)
        self.done, self.failed, self.quiet = len(done), 0, quiet
        self._before = self.done
        self._left = sum(self.weights) - sum(self.weights[i] for i in done)
        self._ran = 0.0
        self._start = time.monotonic()
        self.show()

    def update(self, index: int, failed: bool = False) -> None:
        """Count the finished session of job ``index``."""
        self.done += 1
        self.failed += failed
        self._left -= self.weights[index]
        self._ran += self.weights[index]
        self.show()

    def show(self) -> None:
        """Redraw the line."""
        if self.quiet:
            return
        elapsed = time.monotonic() - self._start
        new = self.done - self._before
        rate = new / elapsed if elapsed > 0 and new else 0.0
        sim_rate = self._ran / elapsed if elapsed > 0 else 0.0
        left = self.total - self.done
        eta = _duration(self._left / sim_rate) if sim_rate else ("0m00s" if not left else "?")
        filled = round(20 * self.done / self.total) if self.total else 20
        fails = f", {self.failed} failed" if self.failed else ""
        print(
            f"\r[{'#' * filled}{'.' * (20 - filled)}] {self.done}/{self.total} sessions{fails}, "
            f"{rate * 60:.1f}/min, ETA {eta}   ",
            end="", file=sys.stderr, flush=True,
        )  # fmt: skip

    def close(self) -> None:
        """End the line."""
        if not self.quiet:
            print(file=sys.stderr)


def _duration(seconds: float) -> str:
    seconds = round(seconds)
    if seconds >= 3600:
        return f"{seconds // 3600}h{seconds % 3600 // 60:02d}m"
    return f"{seconds // 60}m{seconds % 60:02d}s"

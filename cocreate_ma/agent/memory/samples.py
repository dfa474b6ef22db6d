"""The remembered samples of a kernel memory: slots, their order, whitening, bandwidths.

:class:`Samples` keeps (c, a, r) samples in fixed slots (slot ``capacity`` is
a padding dummy that is never valid) with the order they came in, so that a
full memory drops its oldest sample first. Coordinates are also kept
whitened, ``z = (x - x0) / h`` about centres ``x0`` (so that every kernel is
a Euclidean distance, and ``|x|² - 2 x·y + |y|²`` stays accurate for data far
from the origin). The bandwidths ``h`` are fixed by the config, or estimated
by Scott's rule, ``bandwidth_scale · std · N^(-1/(d_c+d_r+4))`` (at least
``bandwidth_floor``), once ``min_samples_for_bandwidth`` samples are held and
again whenever N has grown by ``rebuild_growth``; until then they are
``initial_bandwidth``. :class:`~cocreate_ma.agent.memory.store.KernelMemory`
builds its densities on them.
"""

from __future__ import annotations

from collections import deque

import numpy as np

from cocreate_ma.agent import kernels as fx
from cocreate_ma.agent.memory.config import MemoryConfig

__all__ = ["Samples", "as_vector"]


def as_vector(value: float | tuple[float, ...], dim: int) -> np.ndarray:
    """A setting given as a scalar or per dimension, as a vector of ``dim``."""
    return np.broadcast_to(np.asarray(value, dtype=float), (dim,)).copy()


class Samples:
    """The samples of one memory in their slots, and the bandwidths (module docstring).

    Args:
        config: Settings (dimensions, capacity, bandwidths).

    Raises:
        ValueError: A fixed bandwidth is not positive.
    """

    def __init__(self, config: MemoryConfig) -> None:
        cfg = config
        self.config = cfg
        cap, dc, dr = cfg.capacity, cfg.context_dim, cfg.response_dim
        # Slot ``cap`` is a padding dummy (never valid).
        self._c = np.zeros((cap + 1, dc))
        self._r = np.zeros((cap + 1, dr))
        self._zc = np.zeros((cap + 1, dc))
        self._zr = np.zeros((cap + 1, dr))
        self._zc_sq = np.zeros(cap + 1)
        self._zr_sq = np.zeros(cap + 1)
        self._c0 = np.zeros(dc)
        self._r0 = np.zeros(dr)
        self._a = np.zeros(cap + 1, dtype=np.intp)
        self._seq = np.full(cap + 1, -1, dtype=np.int64)
        self._valid = np.zeros(cap + 1, dtype=bool)
        self._hi = 0
        self._n = 0
        self._next_seq = 0
        self._free: list[int] = list(range(cap - 1, -1, -1))
        self._order: deque[int] = deque()
        self._auto_c = cfg.context_bandwidth is None
        self._auto_r = cfg.response_bandwidth is None
        init = max(cfg.initial_bandwidth, cfg.bandwidth_floor)
        self._h_c = (
            np.full(dc, init) if self._auto_c else as_vector(cfg.context_bandwidth or 0.0, dc)
        )
        self._h_r = (
            np.full(dr, init) if self._auto_r else as_vector(cfg.response_bandwidth or 0.0, dr)
        )
        if np.any(self._h_c <= 0) or np.any(self._h_r <= 0):
            raise ValueError("bandwidths must be positive")
        self._n_at_build = 0

    def __len__(self) -> int:
        return self._n

    @property
    def bandwidths(self) -> tuple[np.ndarray, np.ndarray]:
        """Return copies of the current (context, response) bandwidths."""
        return self._h_c.copy(), self._h_r.copy()

    def samples(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Return the remembered (contexts, actions, responses), oldest first."""
        s = np.fromiter(self._order, dtype=np.intp, count=len(self._order))
        return self._c[s].copy(), self._a[s].copy(), self._r[s].copy()

    def _whiten(self, lo: int, hi: int) -> None:
        self._zc[lo:hi] = (self._c[lo:hi] - self._c0) / self._h_c
        self._zr[lo:hi] = (self._r[lo:hi] - self._r0) / self._h_r
        self._zc_sq[lo:hi] = (self._zc[lo:hi] ** 2).sum(axis=1)
        self._zr_sq[lo:hi] = (self._zr[lo:hi] ** 2).sum(axis=1)

    def _fill(self, contexts: np.ndarray, actions: np.ndarray, responses: np.ndarray) -> int:
        """Put a batch (oldest first) in slots ``0 .. n-1`` of an empty store; return ``n``."""
        n = len(actions)
        self._c[:n], self._r[:n], self._a[:n] = contexts, responses, actions
        self._seq[:n] = np.arange(n)
        self._valid[:n] = True
        self._n, self._next_seq, self._hi = n, n, n
        self._free = list(range(self.config.capacity - 1, n - 1, -1))
        self._order = deque(range(n))
        return n

    def _take_slot(self, context: np.ndarray, action: int, response: np.ndarray) -> int:
        """Put one sample, whitened, in a free slot as the newest; return the slot."""
        slot = self._free.pop()
        self._c[slot] = context
        self._r[slot] = response
        self._a[slot] = action
        self._whiten(slot, slot + 1)
        self._seq[slot] = self._next_seq
        self._next_seq += 1
        self._hi = max(self._hi, slot + 1)
        self._valid[slot] = True
        self._order.append(slot)
        self._n += 1
        return slot

    def _free_oldest(self, slot: int) -> None:
        """Free ``slot``, the oldest sample's."""
        self._valid[slot] = False
        self._seq[slot] = -1
        self._order.popleft()
        self._free.append(slot)
        self._n -= 1

    def _due_for_refit(self) -> bool:
        if not (self._auto_c or self._auto_r):
            return False
        if self._n < self.config.min_samples_for_bandwidth:
            return False
        return self._n_at_build == 0 or self._n >= self.config.rebuild_growth * self._n_at_build

    def _estimate_bandwidths(self) -> None:
        cfg = self.config
        s = np.fromiter(self._order, dtype=np.intp, count=len(self._order))
        factor = cfg.bandwidth_scale * fx.power(
            len(s), -1.0 / (cfg.context_dim + cfg.response_dim + 4)
        )
        if self._auto_c:
            self._h_c = np.maximum(self._c[s].std(axis=0) * factor, cfg.bandwidth_floor)
        if self._auto_r:
            self._h_r = np.maximum(self._r[s].std(axis=0) * factor, cfg.bandwidth_floor)
        # Centring keeps |x|² - 2x·y + |y|² accurate for data far from the origin.
        self._c0 = self._c[s].mean(axis=0)
        self._r0 = self._r[s].mean(axis=0)
        self._n_at_build = len(s)

"""The joint variant: one action kernel in the joint (c, a, r) space, as in the paper.

A Gaussian of ``action_bandwidth`` over the actions' grid postures weights
every sample for every action, in the conditional p(r|c, a) as well as in
p(c, a): an action near a contingent one inherits some of its I. The response
Gram matrix of all samples is cached as the tiles of its lower triangle
(:func:`~cocreate_ma.agent.kernels.tiled_block_sums`; O(N²) memory, 4 N²
bytes, hence ``capacity <= 6000``), and a decision uses the factorisation of
:func:`~cocreate_ma.agent.memory.estimator.dense_stats`: one pass over the
tiles and O(3 · 5 · 125 N) for the action kernel.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from cocreate_ma.agent import kernels as fx
from cocreate_ma.agent.actions import action_kernel, axis_kernel
from cocreate_ma.agent.memory.blocks import gram_rows
from cocreate_ma.agent.memory.config import ActionStats, MemoryConfig
from cocreate_ma.agent.memory.estimator import dense_stats
from cocreate_ma.agent.memory.store import KernelMemory

__all__ = ["JointMemory"]


class JointMemory(KernelMemory, variant="joint"):
    """Kernel memory with the action kernel in the conditional (see the module doc).

    Args:
        config: Settings of the joint variant (``variant="joint"``, the default).
    """

    def __init__(self, config: MemoryConfig | None = None) -> None:
        super().__init__(config)
        with np.errstate(divide="ignore"):
            self._log_ka = fx.log(action_kernel(self.config.action_bandwidth))
        self._axis_k = axis_kernel(self.config.action_bandwidth)
        # The response Gram as the lower triangle's tiles (fx.tiled_block_sums),
        # allocated at the first sample (see _reserve).
        self._tiles = np.zeros((0, fx.TILE, fx.TILE))
        # The prior-point Gram by sample (rows contiguous for the block sums).
        self._pgram = np.zeros((0, len(self._prior_pts)))
        # The last evaluate's context and (I, H, ess) of every action, until
        # the samples change: evaluate_action at that context reads them.
        self._memo: tuple[bytes, np.ndarray] | None = None

    def _reserve(self, hi: int) -> None:
        # The whole capacity at once, never grown by a copy: its pages are
        # zero-filled on first write, so the resident size follows the samples
        # held (the tile rows written so far), and no old and new Gram coexist.
        if fx.n_tiles(hi) <= len(self._tiles):
            return
        cap = self.config.capacity
        self._tiles = np.zeros((fx.n_tiles(cap), fx.TILE, fx.TILE))
        self._pgram = np.zeros((cap, len(self._prior_pts)))

    def __getstate__(self) -> dict[str, Any]:
        """The state to pickle: the written part of the Gram matrices only."""
        state = self.__dict__.copy()
        hi = self._hi
        state["_tiles"] = self._tiles[: fx.n_tiles(hi)].copy()
        state["_pgram"] = self._pgram[:hi].copy()
        return state

    def __setstate__(self, state: dict[str, Any]) -> None:
        """Restore a pickled state, the Gram matrices at full capacity again."""
        tiles, pgram = state.pop("_tiles"), state.pop("_pgram")
        self.__dict__.update(state)
        self._tiles = np.zeros((0, fx.TILE, fx.TILE))
        self._pgram = np.zeros((0, len(self._prior_pts)))
        hi = self._hi
        if hi:
            self._reserve(hi)
            self._tiles[: len(tiles)] = tiles
            self._pgram[:hi] = pgram

    # ------------------------------------------------------------------ hooks

    def _added(self, slot: int, prior_row: np.ndarray) -> None:
        self._memo = None
        hi = self._hi
        self._reserve(hi)
        row = gram_rows(self._zr[:hi], self._zr[slot : slot + 1])[0]
        row[~self._valid[:hi]] = 0.0
        fx.tiled_set_lines(self._tiles, np.array([slot]), row[None, :])
        self._pgram[slot] = prior_row

    def _cache_sample(self, slot: int) -> None:
        # KernelMemory's sums and _added's caches in one compiled call.
        self._memo = None
        hi = self._hi
        self._reserve(hi)
        fx.joint_add_caches(
            slot,
            self._zr,
            self._zr_sq,
            self._valid[:hi],
            self._zp,
            self._gsum,
            self._pgsum,
            self._tiles,
            self._pgram,
        )

    def _removed(self, slot: int) -> None:
        self._memo = None
        fx.tiled_set_lines(self._tiles, np.array([slot]), np.zeros((1, self._hi)))
        self._pgram[slot] = 0.0

    def _gram_chunk(self, start: int, stop: int, rows: np.ndarray) -> None:
        self._memo = None
        self._reserve(self._hi)
        fx.tiled_set_lines(self._tiles, np.arange(start, stop), rows)

    def _refill(self, prior_gram: np.ndarray) -> None:
        self._memo = None
        hi, valid = self._hi, self._valid[: self._hi]
        self._reserve(hi)
        gone = np.flatnonzero(~valid)
        if len(gone):
            fx.tiled_set_lines(self._tiles, gone, np.zeros((len(gone), hi)))
        self._pgram[:hi] = prior_gram.T

    def log_conditional(self, context: np.ndarray, action: int, response: np.ndarray) -> float:
        """Return ``log p(r|c, a)`` in one compiled call (``fx.joint_log_conditional``).

        Compute it before :meth:`add`-ing the observation it scores.
        """
        hi = self._hi
        r = np.asarray(response, dtype=float)
        return fx.joint_log_conditional(
            (np.asarray(context, dtype=float) - self._c0) / self._h_c,
            self._zc,
            self._zc_sq,
            self._valid[:hi],
            self._log_ka[action],
            self._a,
            (r - self._r0) / self._h_r,
            self._zr,
            self._log_ck,
            self._prior_density(r),
            self.config.prior_weight,
        )

    def _load_backend(self, state: dict[str, np.ndarray]) -> None:
        self.rebuild(refit=False)

    # ------------------------------------------------------------------ estimates

    def evaluate(self, context: np.ndarray) -> ActionStats:
        """Estimate I, H, ess and p(c, a) for every action at ``context``.

        Args:
            context: Context ``c``, shape (context_dim,).

        Returns:
            The per-action estimates.
        """
        stats = self._evaluate(context, None)
        key = np.asarray(context, dtype=float).tobytes()
        self._memo = (key, np.stack([stats.info, stats.entropy, stats.ess]))
        return stats

    def evaluate_action(self, context: np.ndarray, action: int) -> tuple[float, float, float]:
        """Return ``(I, H, ess)`` of one action at ``context``: bitwise :meth:`evaluate`'s.

        After an :meth:`evaluate` at the same context, with no sample added,
        removed or refitted since, its values are returned without a pass over
        the Gram matrix; otherwise that action's row is computed in O(N²).
        """
        key = np.asarray(context, dtype=float).tobytes()
        if self._memo is not None and self._memo[0] == key:
            values = self._memo[1][:, action]
        else:
            stats = self._evaluate(context, action)
            values = np.array([stats.info[action], stats.entropy[action], stats.ess[action]])
        return float(values[0]), float(values[1]), float(values[2])

    def _evaluate(self, context: np.ndarray, only: int | None) -> ActionStats:
        self._refresh_marginal()
        if not self._n:
            return self._stats(*self._empty_stats())
        hi = self._hi
        info0, h0 = self._prior_only()
        parts = dense_stats(
            self._scales(),
            (np.asarray(context, dtype=float) - self._c0) / self._h_c,
            self._zc,
            self._zc_sq,
            np.flatnonzero(self._valid[:hi]),
            self._a,
            self._log_ka,
            self._tiles,
            hi,
            self._pgram[:hi],
            self._log_marg_loo,
            self._u_at,
            self._axis_k,
            (info0, h0),
            only,
        )
        return self._stats(*parts)

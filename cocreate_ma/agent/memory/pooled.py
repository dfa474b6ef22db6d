"""The pooled variant: an exact-match conditional, the action kernel on p(c, a) and I.

The conditional p(r|c, a) of action ``a`` involves only the samples taken with
``a``, kept in per-action blocks with cached response Gram matrices
(:mod:`cocreate_ma.agent.memory.blocks`): a decision costs O(N d_c + Σ_a n_a²).
With ``density_action_bandwidth`` the per-action counts behind p(c, a) (hence
trust) are smoothed over the actions' grid postures,
``count(c, a) = Σ_b K[a, b] count_b(c)``, and with ``pool_info`` each action's
I is averaged over the actions under that kernel, weighted by
``K[a, b] (count_b + w0)`` (definitions in :mod:`cocreate_ma.agent.density`).
"""

from __future__ import annotations

import math

import numpy as np

from cocreate_ma.agent import kernels as fx
from cocreate_ma.agent.actions import action_kernel
from cocreate_ma.agent.memory.blocks import BlockStore, Layout
from cocreate_ma.agent.memory.config import ActionStats, MemoryConfig
from cocreate_ma.agent.memory.estimator import flat_stats
from cocreate_ma.agent.memory.store import KernelMemory

__all__ = ["PooledMemory"]


class PooledMemory(KernelMemory, variant="pooled"):
    """Kernel memory with an exact-match conditional (see the module doc).

    Args:
        config: Settings of the pooled variant (``variant="pooled"``).
    """

    def __init__(self, config: MemoryConfig | None = None) -> None:
        super().__init__(config)
        self._blocks = BlockStore(self.config.capacity, len(self._prior_pts))
        self._flat: tuple[Layout, np.ndarray, np.ndarray] | None = None
        dab = self.config.density_action_bandwidth
        # Smoothing of the per-action counts alone: a (125, 125) product per decision.
        self._count_ka = action_kernel(dab) if dab else None

    # ------------------------------------------------------------------ hooks

    def _added(self, slot: int, prior_row: np.ndarray) -> None:
        self._blocks.append(int(self._a[slot]), slot, self._zr, self._zp)
        self._flat = None

    def _removed(self, slot: int) -> None:
        self._blocks.remove(int(self._a[slot]), slot)
        self._flat = None

    def _placed(self, slots: np.ndarray) -> None:
        for slot in slots:
            self._blocks.append(int(self._a[slot]), int(slot))
        self._flat = None

    def _refill(self, prior_gram: np.ndarray) -> None:
        self._blocks.refill(self._zr, self._zp)
        self._flat = None

    def log_conditional(self, context: np.ndarray, action: int, response: np.ndarray) -> float:
        """Return ``log p(r|c, a)``.

        Compute it before :meth:`add`-ing the observation it scores.
        """
        e = self._context_log_weights(context)
        slots, lw = self._conditional_weights(e, action)
        w0 = self.config.prior_weight
        r = np.asarray(response, dtype=float)
        m = float(lw.max()) if lw.size else -np.inf
        zr = (r - self._r0) / self._h_r
        log_kr = self._log_ck - 0.5 * ((self._zr[slots] - zr) ** 2).sum(axis=1)
        u = self._prior_density(r)
        if not np.isfinite(m):
            return fx.log(u) if u > 0 else -math.inf
        log_count = m + fx.log(float(fx.exp(lw - m).sum()))
        terms = [float(fx.logsumexp(lw + log_kr))]
        if u > 0:
            terms.append(fx.log(w0 * u))
        log_z = float(fx.logaddexp(log_count, fx.log(w0)))
        return float(fx.logsumexp(np.asarray(terms))) - log_z

    def _conditional_weights(self, e: np.ndarray, action: int) -> tuple[np.ndarray, np.ndarray]:
        slots = self._blocks.members(action)
        return slots, e[slots]

    def _backend_state(self) -> dict[str, np.ndarray]:
        return self._blocks.state_dict()

    def _load_backend(self, state: dict[str, np.ndarray]) -> None:
        self._blocks.load_state_dict(state, self._zr, self._zp)
        self._flat = None

    # ------------------------------------------------------------------ estimates

    def evaluate(self, context: np.ndarray) -> ActionStats:
        """Estimate I, H, ess and p(c, a) for every action at ``context``.

        Args:
            context: Context ``c``, shape (context_dim,).

        Returns:
            The per-action estimates (I pooled and the count smoothed if so configured).
        """
        self._refresh_marginal()
        e = self._context_log_weights(context)
        info, entropy, ess, log_count = self._empty_stats()
        if self._n:
            layout, log_marg_loo, u_at = self._flat_layout()
            rows = layout.actions
            res = flat_stats(
                self._scales(),
                e[layout.idx],
                layout.starts,
                layout.row_of,
                log_marg_loo,
                u_at,
                lambda pi: BlockStore.apply_gram(layout, pi),
            )
            for dst, src in zip((info, entropy, ess, log_count), res, strict=True):
                dst[rows] = src
            if self._count_ka is not None:
                if self.config.pool_info:
                    info = self._pooled_info(info, log_count)
                log_count = self._smooth_log_count(log_count)
        return self._stats(info, entropy, ess, log_count)

    def _pooled_info(self, info: np.ndarray, log_count: np.ndarray) -> np.ndarray:
        """I averaged over neighbouring actions, each weighted by K[a, b] (count_b + w0)."""
        assert self._count_ka is not None
        with np.errstate(over="ignore"):
            mass = fx.exp(log_count) + self.config.prior_weight
        weights = self._count_ka * mass[None, :]
        pooled: np.ndarray = fx.matvec(weights, info) / weights.sum(axis=1)
        return pooled

    def _smooth_log_count(self, log_count: np.ndarray) -> np.ndarray:
        """``log Σ_b K[a, b] count_b``: the counts under the density's action kernel."""
        top = float(log_count.max())
        if not np.isfinite(top):
            return log_count
        assert self._count_ka is not None
        mass = fx.matvec(self._count_ka, fx.exp(log_count - top))
        with np.errstate(divide="ignore"):
            out: np.ndarray = fx.log(mass) + top
            lost = ~np.isfinite(out)
            if np.any(lost):
                # Counts more than ~745 nats below the largest underflow in the
                # product above; redo those rows in the log domain.
                terms = fx.log(self._count_ka[lost]) + log_count[None, :]
                out[lost] = fx.logsumexp(terms, axis=1)
        return out

    def evaluate_action(self, context: np.ndarray, action: int) -> tuple[float, float, float]:
        """Return ``(I, H, ess)`` of one action at ``context`` in O(n_a²).

        Equal to :meth:`evaluate`'s for that action, except that I is the
        action's own (not pooled over neighbours).
        """
        self._refresh_marginal()
        e = self._context_log_weights(context)
        if not self._blocks.n[action]:
            info, entropy, _, _ = self._empty_stats()
            return float(info[0]), float(entropy[0]), 0.0
        slots = self._blocks.members(action)

        def products(pi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
            q, qp = self._blocks.block_products(action, pi)
            return q, qp[None, :]

        res = flat_stats(
            self._scales(),
            e[slots],
            np.zeros(1, dtype=np.intp),
            np.zeros(len(slots), dtype=np.intp),
            self._log_marg_loo[slots],
            self._u_at[slots],
            products,
        )
        return float(res[0][0]), float(res[1][0]), float(res[2][0])

    def _flat_layout(self) -> tuple[Layout, np.ndarray, np.ndarray]:
        """The blocks' flat layout with the marginal and prior density gathered on it."""
        if self._flat is None:
            layout = self._blocks.layout()
            idx = layout.idx
            self._flat = (layout, self._log_marg_loo[idx], self._u_at[idx])
        return self._flat

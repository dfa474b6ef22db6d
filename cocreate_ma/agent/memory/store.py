"""What every back-end of the kernel memory shares: the marginal, the scores, the state.

:class:`KernelMemory` keeps, on the remembered samples and their bandwidths
(:class:`~cocreate_ma.agent.memory.samples.Samples`), the response marginal
(the cached per-sample sums of the response Gram matrix, updated in O(N) per
sample) and the prior's box, scores an observation (``-log p(r|c, a)``) and
saves and restores its whole state. How the conditional's action
kernel is computed is a back-end's: ``KernelMemory(config)`` returns the one
that ``config.variant`` names (:mod:`cocreate_ma.agent.memory.joint` or
:mod:`cocreate_ma.agent.memory.pooled`).
"""

from __future__ import annotations

import math
from collections import deque
from typing import Any, ClassVar

import numpy as np

from cocreate_ma.agent import kernels as fx
from cocreate_ma.agent.actions import N_ACTIONS
from cocreate_ma.agent.memory.blocks import gram_rows
from cocreate_ma.agent.memory.config import ActionStats, MemoryConfig, saved_config
from cocreate_ma.agent.memory.estimator import Scales
from cocreate_ma.agent.memory.samples import Samples, as_vector

__all__ = ["KernelMemory"]

_TINY = 1e-300
_LOG_2PI = fx.log(2.0 * math.pi)
_CHUNK = 512


class KernelMemory(Samples):
    """Gaussian product-kernel memory over (c, a, r) samples of one rule type.

    ``KernelMemory(config)`` returns the back-end of ``config.variant``: the
    joint action kernel (:class:`~cocreate_ma.agent.memory.joint.JointMemory`,
    ``"joint"``) or the exact-match conditional
    (:class:`~cocreate_ma.agent.memory.pooled.PooledMemory`, ``"pooled"``).
    A back-end names its variant where it is defined
    (``class JointMemory(KernelMemory, variant="joint")``).

    Args:
        config: Settings; defaults to :class:`MemoryConfig()` (the joint variant).

    Raises:
        ValueError: A back-end given a config of another variant.
    """

    #: The variant (``MemoryConfig.variant``) a back-end implements.
    variant: ClassVar[str]
    _variants: ClassVar[dict[str, type[KernelMemory]]] = {}

    def __init_subclass__(cls, *, variant: str, **kwargs: Any) -> None:
        super().__init_subclass__(**kwargs)
        cls.variant = variant
        KernelMemory._variants[variant] = cls

    def __new__(cls, config: MemoryConfig | None = None) -> KernelMemory:
        """Return an instance of the back-end ``config`` names (``cls`` itself if a back-end)."""
        if cls is KernelMemory:
            cls = KernelMemory._variants[(config or MemoryConfig()).variant]
        return super().__new__(cls)

    def __init__(self, config: MemoryConfig | None = None) -> None:
        super().__init__(config or MemoryConfig())
        cfg = self.config
        if cfg.variant != self.variant:
            raise ValueError(f"{type(self).__name__} needs a config of the {self.variant} variant")
        cap, dr = cfg.capacity, cfg.response_dim
        self._gsum = np.zeros(cap + 1)
        self._u_at = np.zeros(cap + 1)
        self._e = np.full(cap + 1, -np.inf)
        self._log_marg_loo = np.zeros(cap + 1)
        self._low = as_vector(cfg.response_low, dr)
        self._high = as_vector(cfg.response_high, dr)
        self._u_box = fx.exp(-float(fx.log(self._high - self._low).sum()))
        m = cfg.prior_points_per_dim
        grid = (np.arange(m) + 0.5) / m
        mesh = np.meshgrid(*([grid] * dr), indexing="ij")
        unit = np.stack([g.ravel() for g in mesh], axis=1)
        self._prior_pts = self._low + unit * (self._high - self._low)
        self._pgsum = np.zeros(len(self._prior_pts))
        self._log_pmarg = np.zeros(len(self._prior_pts))
        self._mean_log_pmarg = 0.0
        self._prior_values: tuple[float, float] | None = None
        self._marg_dirty = True
        self._set_constants()

    # ------------------------------------------------------------------ back-end hooks

    def _added(self, slot: int, prior_row: np.ndarray) -> None:
        """Cache what the back-end needs of the sample just put in ``slot``."""
        raise NotImplementedError

    def _removed(self, slot: int) -> None:
        """Forget the back-end's caches of ``slot`` (still valid when called)."""
        raise NotImplementedError

    def _placed(self, slots: np.ndarray) -> None:
        """Register a batch of samples whose caches :meth:`rebuild` will fill."""

    def _gram_chunk(self, start: int, stop: int, rows: np.ndarray) -> None:
        """See rows ``start:stop`` of the response Gram matrix during :meth:`rebuild`."""

    def _refill(self, prior_gram: np.ndarray) -> None:
        """Recompute the back-end's caches at the end of :meth:`rebuild`."""
        raise NotImplementedError

    def _backend_state(self) -> dict[str, np.ndarray]:
        """The back-end's own part of :meth:`state_dict`."""
        return {}

    def _load_backend(self, state: dict[str, np.ndarray]) -> None:
        """Restore the back-end's caches after the samples of ``state`` are in place."""
        raise NotImplementedError

    def evaluate(self, context: np.ndarray) -> ActionStats:
        """Estimate I, H, ess and p(c, a) for every action at ``context``.

        Args:
            context: Context ``c``, shape (context_dim,).

        Returns:
            The per-action estimates.
        """
        raise NotImplementedError

    def evaluate_action(self, context: np.ndarray, action: int) -> tuple[float, float, float]:
        """Return ``(I, H, ess)`` of one action at ``context``, as :meth:`evaluate` would.

        I is the action's own (not pooled over neighbours).
        """
        raise NotImplementedError

    # ------------------------------------------------------------------ basics

    def _set_constants(self) -> None:
        dc, dr = self.config.context_dim, self.config.response_dim
        self._log_vc = 0.5 * dc * _LOG_2PI + float(fx.log(self._h_c).sum())
        self._log_ck = -(0.5 * dr * _LOG_2PI + float(fx.log(self._h_r).sum()))
        self._ck = fx.exp(self._log_ck)
        self._kernel_entropy = 0.5 * dr - self._log_ck
        self._zp = (self._prior_pts - self._r0) / self._h_r

    def _scales(self) -> Scales:
        return Scales(
            ck=self._ck,
            u_box=self._u_box,
            kernel_entropy=self._kernel_entropy,
            prior_weight=self.config.prior_weight,
            mean_log_pmarg=self._mean_log_pmarg,
        )

    @classmethod
    def from_samples(
        cls,
        contexts: np.ndarray,
        actions: np.ndarray,
        responses: np.ndarray,
        config: MemoryConfig | None = None,
    ) -> KernelMemory:
        """Build a memory from samples in one batch (oldest first), in O(N²).

        Equivalent to adding them one by one with the bandwidths frozen at the
        batch estimate (or the fixed ones); beyond ``capacity`` the oldest are
        dropped.
        """
        mem = cls(config)
        cap = mem.config.capacity
        contexts, responses = np.atleast_2d(contexts)[-cap:], np.atleast_2d(responses)[-cap:]
        actions = np.asarray(actions, dtype=np.intp)[-cap:]
        if np.any((actions < 0) | (actions >= N_ACTIONS)):
            raise ValueError(f"actions must be in [0, {N_ACTIONS})")
        n = mem._fill(contexts, actions, responses)
        for slot in range(n):
            mem._u_at[slot] = mem._prior_density(mem._r[slot])
        mem._placed(np.arange(n))
        refit = (mem._auto_c or mem._auto_r) and n >= mem.config.min_samples_for_bandwidth
        mem.rebuild(refit=refit)
        return mem

    # ------------------------------------------------------------------ adding

    def add(self, context: np.ndarray, action: int, response: np.ndarray) -> None:
        """Remember one sample in O(N); drops the oldest sample when full.

        Args:
            context: Context ``c``, shape (context_dim,).
            action: Action index in [0, 125).
            response: Response ``r``, shape (response_dim,).
        """
        if not 0 <= action < N_ACTIONS:
            raise ValueError(f"action must be in [0, {N_ACTIONS}), got {action}")
        if self._n == self.config.capacity:
            self._evict(self._order[0])
        slot = self._take_slot(context, action, response)
        self._u_at[slot] = self._prior_density(self._r[slot])
        self._cache_sample(slot)
        self._marg_dirty = True
        if self._due_for_refit():
            self.rebuild(refit=True)

    def _cache_sample(self, slot: int) -> None:
        """The marginal's sums and the back-end's caches of the sample just put in ``slot``."""
        g = self._response_gram(slot)
        self._gsum[: self._hi] += g
        self._gsum[slot] = 1.0 + g.sum()
        gp = gram_rows(self._zp, self._zr[slot : slot + 1])[0]
        self._pgsum += gp
        self._added(slot, gp)

    def _prior_density(self, r: np.ndarray) -> float:
        inside = bool(np.all((r >= self._low) & (r <= self._high)))
        return self._u_box if inside else 0.0

    def _response_gram(self, slot: int) -> np.ndarray:
        """Unnormalised response kernel between ``slot`` and every other valid slot.

        Uses ``|x|² - 2 x·y + |y|²`` (one matrix-vector product); only the cached
        marginal sums are built from it.
        """
        hi = self._hi
        z = self._zr[slot]
        d2 = self._zr_sq[:hi] - 2.0 * fx.matvec(self._zr[:hi], z) + self._zr_sq[slot]
        g: np.ndarray = fx.exp(-0.5 * np.maximum(d2, 0.0))
        g[~self._valid[:hi]] = 0.0
        g[slot] = 0.0
        return g

    def _evict(self, slot: int) -> None:
        g = self._response_gram(slot)
        self._gsum[: self._hi] -= g
        self._gsum[slot] = 0.0
        self._pgsum -= gram_rows(self._zp, self._zr[slot : slot + 1])[0]
        self._removed(slot)
        self._free_oldest(slot)
        self._marg_dirty = True

    # ------------------------------------------------------------------ rebuilding

    def rebuild(self, refit: bool = False) -> None:
        """Recompute every cached quantity from the raw samples, in O(N²).

        Args:
            refit: Re-estimate the automatic bandwidths first (fixed ones stay).
        """
        if refit:
            self._estimate_bandwidths()
        self._set_constants()
        hi, valid = self._hi, self._valid[: self._hi]
        self._whiten(0, hi)
        zr = self._zr[:hi]
        for start in range(0, hi, _CHUNK):
            stop = min(start + _CHUNK, hi)
            block = gram_rows(zr, zr[start:stop])
            block[:, ~valid] = 0.0
            self._gsum[start:stop] = block.sum(axis=1)
            self._gram_chunk(start, stop, block)
        self._gsum[:hi][~valid] = 0.0
        pg = gram_rows(zr, self._zp)
        pg[:, ~valid] = 0.0
        self._pgsum = pg.sum(axis=1)
        self._refill(pg)
        self._marg_dirty = True

    # ------------------------------------------------------------------ estimates

    def _refresh_marginal(self) -> None:
        if not self._marg_dirty:
            return
        hi, w0 = self._hi, self.config.prior_weight
        log_norm = fx.log(self._n + w0)
        self._log_pmarg = fx.log(self._ck * self._pgsum + w0 * self._u_box) - log_norm
        self._mean_log_pmarg = float(self._log_pmarg.mean())
        self._prior_values = None
        if self._n:
            n_loo = self._n - 1 + w0
            self._log_marg_loo[:hi] = fx.log(
                np.maximum(self._ck * (self._gsum[:hi] - 1.0) + w0 * self._u_at[:hi], _TINY)
            ) - fx.log(n_loo)
            self._log_marg_loo[:hi][~self._valid[:hi]] = 0.0
        self._marg_dirty = False

    def _context_log_weights(self, context: np.ndarray) -> np.ndarray:
        hi = self._hi
        z = (np.asarray(context, dtype=float) - self._c0) / self._h_c
        e = self._e
        d2 = self._zc_sq[:hi] - 2.0 * fx.matvec(self._zc[:hi], z) + float((z * z).sum())
        np.multiply(np.maximum(d2, 0.0), -0.5, out=e[:hi])
        e[:hi][~self._valid[:hi]] = -np.inf
        return e

    def _prior_only(self) -> tuple[float, float]:
        """``(I, H)`` of an action without any sample: the prior alone.

        Kept until the marginal changes (``_refresh_marginal``).
        """
        if self._prior_values is None:
            info0 = float(np.mean(fx.log(self._u_box) - self._log_pmarg))
            self._prior_values = (info0, -fx.log(self._u_box))
        return self._prior_values

    def _empty_stats(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Values for actions without any sample: the prior alone."""
        info0, h0 = self._prior_only()
        return (
            np.full(N_ACTIONS, info0),
            np.full(N_ACTIONS, h0),
            np.zeros(N_ACTIONS),
            np.full(N_ACTIONS, -np.inf),
        )

    def _stats(
        self, info: np.ndarray, entropy: np.ndarray, ess: np.ndarray, log_count: np.ndarray
    ) -> ActionStats:
        with np.errstate(divide="ignore"):
            log_n = fx.log(self._n) if self._n else np.inf
        return ActionStats(
            info=info,
            entropy=entropy,
            ess=ess,
            log_count=log_count,
            log_density=log_count - log_n - self._log_vc,
            n_total=self._n,
        )

    def log_conditional(self, context: np.ndarray, action: int, response: np.ndarray) -> float:
        """Return ``log p(r|c, a)``.

        Compute it before :meth:`add`-ing the observation it scores.
        """
        raise NotImplementedError

    def surprise(self, context: np.ndarray, action: int, response: np.ndarray) -> float:
        """Return ``-log p(r|c, a)`` for an observed response, before adding it."""
        return -self.log_conditional(context, action, response)

    # ------------------------------------------------------------------ state

    def state_dict(self) -> dict[str, np.ndarray]:
        """Return the full state as a dict of numpy arrays (copies)."""
        hi = self._hi
        return {
            "config": np.asarray(repr(self.config)),
            "context": self._c[:hi].copy(),
            "response": self._r[:hi].copy(),
            "action": self._a[:hi].copy(),
            "seq": self._seq[:hi].copy(),
            "valid": self._valid[:hi].copy(),
            "gram_sum": self._gsum[:hi].copy(),
            "prior_gram_sum": self._pgsum.copy(),
            "order": np.fromiter(self._order, dtype=np.intp, count=len(self._order)),
            "free": np.asarray(self._free, dtype=np.intp),
            **self._backend_state(),
            "bandwidths": np.concatenate([self._h_c, self._h_r]),
            "offsets": np.concatenate([self._c0, self._r0]),
            "counters": np.asarray([self._n, self._next_seq, self._n_at_build, hi], np.int64),
        }

    @classmethod
    def from_state_dict(cls, state: dict[str, np.ndarray], config: MemoryConfig) -> KernelMemory:
        """Rebuild a memory saved by :meth:`state_dict` (same config required).

        A setting the saved config does not name (saved before it existed)
        counts as its default; one it names that no longer exists is ignored.
        """
        if saved_config(str(state["config"])) != config:
            raise ValueError("state was saved with a different MemoryConfig")
        mem = cls(config)
        n, next_seq, n_at_build, hi = (int(x) for x in state["counters"])
        dc = config.context_dim
        mem._h_c = state["bandwidths"][:dc].copy()
        mem._h_r = state["bandwidths"][dc:].copy()
        mem._n, mem._next_seq, mem._n_at_build, mem._hi = n, next_seq, n_at_build, hi
        mem._c[:hi], mem._r[:hi] = state["context"], state["response"]
        mem._a[:hi], mem._seq[:hi], mem._valid[:hi] = state["action"], state["seq"], state["valid"]
        mem._gsum[:hi] = state["gram_sum"]
        mem._pgsum = state["prior_gram_sum"].copy()
        mem._order = deque(int(s) for s in state["order"])
        mem._free = [int(s) for s in state["free"]]
        mem._c0 = state["offsets"][:dc].copy()
        mem._r0 = state["offsets"][dc:].copy()
        mem._set_constants()
        mem._whiten(0, hi)
        for s in range(hi):
            mem._u_at[s] = mem._prior_density(mem._r[s]) if mem._valid[s] else 0.0
        mem._load_backend(state)
        # The saved sums, not recomputed ones: a resumed memory continues bitwise.
        mem._gsum[:hi] = state["gram_sum"]
        mem._pgsum = state["prior_gram_sum"].copy()
        mem._marg_dirty = True
        return mem

"""Kernel memory of one rule type: remembered (c, a, r) samples and their densities.

The memory estimates, for a context ``c`` and all 125 actions at once, the
paper's response-predictability information (eq. 3)::

    I(c, a; R) = ∫ p(r|c,a) log(p(r|c,a) / p(r)) dr,

the conditional entropy ``H(R|c,a)``, the density ``p(c, a)`` and, for an
observed response, the surprise ``-log p(r|c,a)``.

Definitions (all kernels Gaussian, bandwidths diagonal and frozen between
rebuilds; coordinates are whitened once, ``z = x / h``, so every kernel is a
Euclidean distance):

* Context weight of sample ``j`` for action ``a``: ``W_aj = K_a[a, a_j] ·
  exp(-|zc - zc_j|² / 2)``. The context factor peaks at 1, so weights are in
  *sample equivalents*: a sample at exactly ``(c, a)`` counts 1 (exact-match
  action kernel). ``count(c,a) = Σ_j W_aj`` and
  ``p(c,a) = count / (N · (2π)^(d_c/2) Π h_c)``.
* Conditional: ``p(r|c,a) = (Σ_j W_aj K_r(r - r_j) + w0 · u(r)) / (count + w0)``,
  where ``u`` is the uniform density over the response box and ``w0`` the prior
  weight (``prior_weight``, in sample equivalents; DESIGN open point 3). An
  unexperienced (c, a) thus has a broad conditional and a large KL from a
  concentrated marginal: the paper's over-estimation, left to trust to temper.
* Marginal: ``p(r) = (Σ_j K_r(r - r_j) + w0 · u(r)) / (N + w0)``. Giving the
  marginal the same prior bounds the log ratio by about ``log((N + w0) / w0)``.
* ``I`` averages ``log(p(r|c,a) / p(r))`` under ``p(r|c,a)``: at the remembered
  responses (weight ``W_aj / (count + w0)`` each) and, for the prior's share
  ``w0 / (count + w0)``, on a midpoint grid of ``prior_points_per_dim ** d_r``
  points in the box. Two estimators (``estimator``):

  - ``"resubstitution"``: each remembered response is scored by densities that
    contain its own kernel. Where a response is alone within its kernel this
    ignores the kernel's spread and overstates the exact KL of the kernel
    estimate by up to ``d_r / 2`` nats (1.5 for ``d_r = 3``); with ess 1-2 per
    (c, a), I is then mostly that bias (~ln(K(0)/p(r)) whatever the rule), and a
    real contingency differs only by ``~ln(ess)``. Exact identities hold: equal
    weights give 0, far-apart single samples give ``ln N``.
  - ``"loo"`` (default): leave-one-out, each remembered response is scored by
    the conditional and marginal *without itself* (its own kernel and weight
    removed; the prior keeps the conditional defined). This removes the
    self-match term, so a single sample carries no evidence and agreeing samples
    do; the remaining bias is small and negative (about -0.01 nats on
    independent 1-D data at N = 1000). It needs ``prior_weight > 0``.

  At the default bandwidths, with 6-D contexts, 125 actions and independent
  responses, the mean I over experienced actions is 0.89 / 0.66 / 0.43 nats
  (resubstitution; median ess 1.5 / 3.3 / 7.9) and -0.13 / -0.23 / -0.11
  (leave-one-out) at N = 200 / 1000 / 5000.

  Report ``ess`` beside I either way.
* ``H`` uses the same weights and scoring (for ``"loo"`` it is the held-out mean
  surprise, the natural baseline for a new response's surprise), raised where
  needed to the exact lower bound of a mixture's entropy,
  ``Σ_j π_j H(K_r) + π_0 log V`` (``V`` the box volume). Resubstitution alone
  understates the entropy of the kernel estimate by up to ``d_r / 2`` (exactly
  that for a lone kernel); with the bound, H never falls below one kernel's
  entropy (prior off).

Defaults and their evidence (toy, 6 seeds: 6-D contexts, random actions, two of
125 actions with a fixed response, the rest uniform; AUC of the two among the
experienced actions by I): exact action match beats a Gaussian action kernel
(N = 600, clustered contexts: 0.83 vs 0.59 at 0.1, 0.54 at 0.2 — the neighbours
of a contingent action dilute it); twice Scott's bandwidth beats Scott's (0.83
vs 0.76 with LOO; resubstitution 0.77 vs 0.59); leave-one-out beats
resubstitution (N = 180: 0.66 vs 0.63; N = 600: 0.83 vs 0.77). A smaller prior
sharpens it further (w0 = 0.3: 0.72 / 0.90) but the prior drives exploration,
so ``prior_weight`` stays at DESIGN's lead of one sample.

Action kernel: exact match (``action_bandwidth = 0``, this class's default) keeps
each action's samples in a block with a cached response Gram matrix
(:mod:`cocreate_ma.agent.blocks`): a decision costs O(N d_c + Σ_a n_a²), about
O(N²/125). A Gaussian over the actions' grid postures (``action_bandwidth > 0``,
as in the paper, whose kernels sit in the joint (c, a, r) space) uses a dense
Gram matrix of all samples and the factorisation of
:func:`~cocreate_ma.agent.estimator.dense_stats`: O(N² + 125² N) per decision,
for memories of a few thousand samples (``capacity`` at most 4096).

The agent uses an action kernel of 0.1 in both (its default). With exact
matching everywhere an untried action has count 0, hence trust 0 and motiv 0,
and the agent locks onto the first few actions it tried (3-10 distinct actions
in 180 s in the real world and on a toy); a neighbour's sample gives untried
actions a little trust and the prior a large I, and 70-96 distinct actions are
tried with γ = 3 (about 50-60 with γ = 1, 20-30 without habituation).

An action kernel on the density alone (``density_action_bandwidth``, with an
exact-match conditional) smooths only the per-action counts behind ``p(c, a)``
and trust, ``count(c, a) = Σ_b K[a, b] count_b(c)``, a (125, 125) product per
decision, so a decision costs what exact matching costs: 0.4-1 ms at N =
1000-5000 on a quiet machine (medians vary up to 2x with load) instead of
8-50 ms at N = 1000-4000 for the dense path (both memories,
``benchmarks/decision.py``). It explores too, a little less (an untried
action's conditional is the prior alone, whose I is large: 75-80 against 109
distinct actions in 180 s with γ = 3 and a still partner) and detects
contingent actions better on the toy above, but in the real world it made the
paper's games emerge less often (passing 7 vs 14 of 40 sessions, drop-take 11
vs 15; seeds 20-59). With the dense path, an action near a contingent one
inherits some of its I (its conditional contains the neighbour's responses);
``pool_info`` gives exact matching that generalisation at no cost: each
action's I is averaged over the actions under the density's kernel, weighted
by ``K[a, b] (count_b + w0)``. Averaging KLs is not the KL of the averaged
conditional: where neighbours answer differently it says "predictable" where
the dense path says "mixed". Over seeds 0-59 (γ = 3, 180 s, the five game
scenarios) the pooled variant made passing / drop-take / feint /
complementary / rolling emerge in 20 / 22 / 8 / 7 / 0 of 60 sessions, the
dense path in 24 / 25 / 7 / 6 / 0: no difference n = 60 can show. The default
stays the dense path, the paper's joint kernel; the pooled variant is the fast
one (``CoCreationAgent(density_action_bandwidth=0.1, pool_info=True)``).

Truncation (``truncation = τ``, nats): a sample enters the sums of I and H for
an action only if its log weight for that action is above the action's largest
minus ``τ`` (with an action kernel: for at least one action, so that the
factorised products stay exact on the kept set). The dropped samples leave the
conditional's mixture *and* the outer average; ``count``, ``ess``, the
normalisation ``count + w0`` (hence the prior's share) and the marginal still
use every sample, and leave-one-out removes a kept response's own kernel and
weight as before. ``math.inf`` is the exact path. When fewer than half the
block entries are kept the products run over the kept pairs only (O(Σ_a |S_a|²)
instead of O(Σ_a n_a²)). Measured (20 contexts each; uniform 6-D contexts at
N = 1000 / 5000, clustered and lattice contexts at N = 3000, the memories of a
900 s ``ball_passing`` session): largest |ΔI|, |ΔH| of 1e-2 to 9e-2 nats at
τ = 5, 1e-5 to 2e-4 at τ = 10, 7e-7 at τ = 15, and at most 2e-15 at τ = 20 and
the default 25. But at the default bandwidths (twice Scott's) the context
weights are *not* concentrated in support, only in mass: a 6-D context cloud
spans only ~3-4 bandwidths per dimension, so every sample of an action lies
within ~15 nats of its largest weight. The fraction kept is 1.00 at τ = 15-25
on all those data (0.96 / 0.89 at τ = 10 for uniform N = 5000 / 20000, 0.59 /
0.36 at τ = 5); only the ball rule's action-kernel memory drops 15% (its
``i_hold`` dimension at the bandwidth floor splits the samples). So the
default cut is exact in effect and does not make a decision cheaper; it pays
off for memories whose contexts span many bandwidths.

Eviction: when ``capacity`` samples are held, adding one first drops the oldest.
"""

from __future__ import annotations

import ast
import dataclasses
import math
import re
from collections import deque
from dataclasses import dataclass

import numpy as np

from cocreate_ma.agent.actions import N_ACTIONS, action_kernel
from cocreate_ma.agent.blocks import BlockStore, Layout, gram_rows
from cocreate_ma.agent.estimator import Scales, dense_stats, flat_stats

__all__ = ["ActionStats", "KernelMemory", "MemoryConfig"]

_TINY = 1e-300
_DENSE_MAX_CAPACITY = 4096
_LOG_2PI = math.log(2.0 * math.pi)


@dataclass(frozen=True)
class MemoryConfig:
    """Settings of one kernel memory.

    Attributes:
        context_dim: Dimension of the context ``c``.
        response_dim: Dimension of the response ``r``.
        capacity: Most samples held; the oldest is dropped beyond it.
        response_low: Lower corner of the response box (scalar or per dimension).
        response_high: Upper corner of the response box.
        prior_weight: Weight of the uniform prior pseudo-observation, in sample
            equivalents (0 switches it off).
        prior_points_per_dim: Midpoint-grid points per response dimension used to
            integrate over the prior's share.
        action_bandwidth: Action kernel bandwidth in posture units (0: exact match)
            of the conditional p(r|c, a), hence of I and H.
        density_action_bandwidth: Action kernel bandwidth of the density p(c, a)
            alone (``ActionStats.log_count``, behind trust), with an exact-match
            conditional; ``None``: the conditional's kernel (see the module doc).
        pool_info: With ``density_action_bandwidth``, report each action's I
            averaged over the actions under that kernel, each weighted by
            ``K[a, b] (count_b + w0)`` (see the module doc).
        context_bandwidth: Fixed context bandwidths (scalar or per dimension);
            ``None`` estimates them from the data.
        response_bandwidth: Fixed response bandwidths; ``None`` estimates them.
        bandwidth_scale: Multiplies Scott's factor ``N^(-1/(d_c+d_r+4))``.
        bandwidth_floor: Smallest estimated bandwidth (so constant responses stay
            non-singular).
        initial_bandwidth: Bandwidth used until ``min_samples_for_bandwidth``.
        min_samples_for_bandwidth: Samples needed before bandwidths are estimated.
        rebuild_growth: Bandwidths are re-estimated when N has grown by this
            factor since the last estimate.
    """

    context_dim: int = 6
    response_dim: int = 3
    capacity: int = 20_000
    response_low: float | tuple[float, ...] = 0.0
    response_high: float | tuple[float, ...] = 1.0
    prior_weight: float = 1.0
    prior_points_per_dim: int = 3
    action_bandwidth: float = 0.0
    density_action_bandwidth: float | None = None
    pool_info: bool = False
    context_bandwidth: float | tuple[float, ...] | None = None
    response_bandwidth: float | tuple[float, ...] | None = None
    bandwidth_scale: float = 2.0
    bandwidth_floor: float = 0.02
    initial_bandwidth: float = 0.1
    min_samples_for_bandwidth: int = 20
    rebuild_growth: float = 1.5

    def __post_init__(self) -> None:
        if not (math.isfinite(self.prior_weight) and self.prior_weight > 0):
            raise ValueError(
                "prior_weight must be finite and > 0 (leave-one-out needs it),"
                f" got {self.prior_weight}"
            )
        if self.context_dim < 1 or self.response_dim < 1:
            raise ValueError("context_dim and response_dim must be at least 1")
        if self.capacity < 1:
            raise ValueError("capacity must be at least 1")
        if self.action_bandwidth > 0 and self.capacity > _DENSE_MAX_CAPACITY:
            raise ValueError(
                f"action_bandwidth > 0 needs capacity <= {_DENSE_MAX_CAPACITY}"
                f" (got {self.capacity})"
            )
        if not (math.isfinite(self.action_bandwidth) and self.action_bandwidth >= 0):
            raise ValueError(
                f"action_bandwidth must be finite and >= 0, got {self.action_bandwidth}"
            )
        if self.density_action_bandwidth is not None:
            dab = self.density_action_bandwidth
            if not (math.isfinite(dab) and dab >= 0):
                raise ValueError(f"density_action_bandwidth must be finite and >= 0, got {dab}")
            if self.action_bandwidth > 0:
                raise ValueError(
                    "density_action_bandwidth needs an exact-match conditional"
                    " (action_bandwidth = 0); leave it None to share the action kernel"
                )
        if self.pool_info and not self.density_action_bandwidth:
            raise ValueError("pool_info needs a density_action_bandwidth to pool with")
        if self.prior_weight < 0 or self.action_bandwidth < 0:
            raise ValueError("prior_weight and action_bandwidth must be >= 0")
        low = np.broadcast_to(np.asarray(self.response_low, float), (self.response_dim,))
        high = np.broadcast_to(np.asarray(self.response_high, float), (self.response_dim,))
        if np.any(high <= low):
            raise ValueError("response_high must exceed response_low in every dimension")
        if self.bandwidth_floor <= 0 or self.initial_bandwidth <= 0:
            raise ValueError("bandwidth_floor and initial_bandwidth must be positive")
        if self.rebuild_growth <= 1.0:
            raise ValueError("rebuild_growth must exceed 1")


@dataclass(frozen=True)
class ActionStats:
    """Per-action estimates at one context, each of shape (125,).

    Attributes:
        info: ``I(c, a; R)`` in nats (resubstitution estimate, see module doc).
        entropy: ``H(R|c, a)`` in nats (NaN where undefined: no data, no prior).
        ess: Effective number of remembered samples behind the conditional,
            ``(Σ W)² / Σ W²`` (prior excluded; 0 for no data).
        log_count: ``log Σ_j W_aj``, the kernel mass at (c, a) in sample equivalents
            (under ``density_action_bandwidth``'s kernel if set).
        log_density: ``log p(c, a)``.
        n_total: Number of samples in memory.
    """

    info: np.ndarray
    entropy: np.ndarray
    ess: np.ndarray
    log_count: np.ndarray
    log_density: np.ndarray
    n_total: int


def _saved_config(text: str) -> MemoryConfig | None:
    """The :class:`MemoryConfig` whose ``repr`` is ``text`` (None if it is not one)."""
    try:
        # repr writes infinity as a bare name, which literal_eval refuses.
        call = ast.parse(re.sub(r"\binf\b", "1e999", text), mode="eval").body
        if not (isinstance(call, ast.Call) and getattr(call.func, "id", "") == "MemoryConfig"):
            return None
        known = {f.name for f in dataclasses.fields(MemoryConfig)}
        values = {k.arg: ast.literal_eval(k.value) for k in call.keywords if k.arg in known}
        return MemoryConfig(**values)
    except (SyntaxError, ValueError, TypeError):
        return None


def _as_vector(value: float | tuple[float, ...], dim: int) -> np.ndarray:
    return np.broadcast_to(np.asarray(value, dtype=float), (dim,)).copy()


class KernelMemory:
    """Gaussian product-kernel memory over (c, a, r) samples of one rule type.

    Args:
        config: Settings; defaults to :class:`MemoryConfig()`.
    """

    def __init__(self, config: MemoryConfig | None = None) -> None:
        cfg = config or MemoryConfig()
        self.config = cfg
        cap, dc, dr = cfg.capacity, cfg.context_dim, cfg.response_dim
        self._pad = cap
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
        self._gsum = np.zeros(cap + 1)
        self._u_at = np.zeros(cap + 1)
        self._e = np.full(cap + 1, -np.inf)
        self._log_marg_loo = np.zeros(cap + 1)
        self._hi = 0
        self._n = 0
        self._next_seq = 0
        self._free: list[int] = list(range(cap - 1, -1, -1))
        self._order: deque[int] = deque()
        self._low = _as_vector(cfg.response_low, dr)
        self._high = _as_vector(cfg.response_high, dr)
        self._u_box = float(np.exp(-np.log(self._high - self._low).sum()))
        m = cfg.prior_points_per_dim
        grid = (np.arange(m) + 0.5) / m
        mesh = np.meshgrid(*([grid] * dr), indexing="ij")
        unit = np.stack([g.ravel() for g in mesh], axis=1)
        self._prior_pts = self._low + unit * (self._high - self._low)
        self._pgsum = np.zeros(len(self._prior_pts))
        self._log_pmarg = np.zeros(len(self._prior_pts))
        self._mean_log_pmarg = 0.0
        self._marg_dirty = True
        self._blocks = BlockStore(cap, len(self._prior_pts))
        self._flat: tuple[Layout, np.ndarray, np.ndarray] | None = None
        self._dense = cfg.action_bandwidth > 0
        # Smoothing of the per-action counts alone: a (125, 125) product per decision.
        self._count_ka = (
            action_kernel(cfg.density_action_bandwidth) if cfg.density_action_bandwidth else None
        )
        if self._dense:
            with np.errstate(divide="ignore"):
                self._log_ka = np.log(action_kernel(cfg.action_bandwidth))
            # Grown on demand (see _reserve_dense): a full-capacity Gram is large.
            self._gram_full = np.zeros((0, 0))
            self._pgram_full = np.zeros((len(self._prior_pts), 0))
        self._auto_c = cfg.context_bandwidth is None
        self._auto_r = cfg.response_bandwidth is None
        init = max(cfg.initial_bandwidth, cfg.bandwidth_floor)
        self._h_c = (
            np.full(dc, init) if self._auto_c else _as_vector(cfg.context_bandwidth or 0.0, dc)
        )
        self._h_r = (
            np.full(dr, init) if self._auto_r else _as_vector(cfg.response_bandwidth or 0.0, dr)
        )
        if np.any(self._h_c <= 0) or np.any(self._h_r <= 0):
            raise ValueError("bandwidths must be positive")
        self._n_at_build = 0
        self._set_constants()

    # ------------------------------------------------------------------ basics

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

    def _set_constants(self) -> None:
        dc, dr = self.config.context_dim, self.config.response_dim
        self._log_vc = 0.5 * dc * _LOG_2PI + float(np.log(self._h_c).sum())
        self._log_ck = -(0.5 * dr * _LOG_2PI + float(np.log(self._h_r).sum()))
        self._ck = math.exp(self._log_ck)
        self._kernel_entropy = 0.5 * dr - self._log_ck
        self._zp = (self._prior_pts - self._r0) / self._h_r

    def _whiten(self, lo: int, hi: int) -> None:
        self._zc[lo:hi] = (self._c[lo:hi] - self._c0) / self._h_c
        self._zr[lo:hi] = (self._r[lo:hi] - self._r0) / self._h_r
        self._zc_sq[lo:hi] = (self._zc[lo:hi] ** 2).sum(axis=1)
        self._zr_sq[lo:hi] = (self._zr[lo:hi] ** 2).sum(axis=1)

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
        n = len(actions)
        mem._c[:n], mem._r[:n], mem._a[:n] = contexts, responses, actions
        mem._seq[:n] = np.arange(n)
        mem._valid[:n] = True
        mem._n, mem._next_seq, mem._hi = n, n, n
        mem._free = list(range(cap - 1, n - 1, -1))
        mem._order = deque(range(n))
        for slot in range(n):
            mem._u_at[slot] = mem._prior_density(mem._r[slot])
            mem._blocks.append(int(actions[slot]), slot)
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
        slot = self._free.pop()
        self._c[slot] = context
        self._r[slot] = response
        self._a[slot] = action
        self._whiten(slot, slot + 1)
        self._u_at[slot] = self._prior_density(self._r[slot])
        self._seq[slot] = self._next_seq
        self._next_seq += 1
        self._hi = max(self._hi, slot + 1)
        g = self._response_gram(slot)
        self._gsum[: self._hi] += g
        self._gsum[slot] = 1.0 + g.sum()
        gp = gram_rows(self._zp, self._zr[slot : slot + 1])[0]
        self._pgsum += gp
        self._valid[slot] = True
        self._order.append(slot)
        self._n += 1
        self._blocks.append(action, slot, self._zr, self._zp)
        if self._dense:
            self._reserve_dense(self._hi)
            row = gram_rows(self._zr[: self._hi], self._zr[slot : slot + 1])[0]
            row[~self._valid[: self._hi]] = 0.0
            self._gram_full[slot, : self._hi] = row
            self._gram_full[: self._hi, slot] = row
            self._pgram_full[:, slot] = gp
        self._marg_dirty = True
        self._flat = None
        if self._due_for_refit():
            self.rebuild(refit=True)

    def _reserve_dense(self, hi: int) -> None:
        size = len(self._gram_full)
        if hi <= size:
            return
        new = min(self.config.capacity, max(2 * size, hi, 64))
        gram = np.zeros((new, new))
        gram[:size, :size] = self._gram_full
        pgram = np.zeros((len(self._prior_pts), new))
        pgram[:, :size] = self._pgram_full
        self._gram_full, self._pgram_full = gram, pgram

    def _prior_density(self, r: np.ndarray) -> float:
        inside = bool(np.all((r >= self._low) & (r <= self._high)))
        return self._u_box if inside else 0.0

    def _response_gram(self, slot: int) -> np.ndarray:
        """Unnormalised response kernel between ``slot`` and every other valid slot.

        Uses ``|x|² - 2 x·y + |y|²`` (one matrix-vector product); only the cached
        marginal sums are built from it, never the block Gram matrices.
        """
        hi = self._hi
        z = self._zr[slot]
        d2 = self._zr_sq[:hi] - 2.0 * (self._zr[:hi] @ z) + self._zr_sq[slot]
        g: np.ndarray = np.exp(-0.5 * np.maximum(d2, 0.0))
        g[~self._valid[:hi]] = 0.0
        g[slot] = 0.0
        return g

    def _evict(self, slot: int) -> None:
        g = self._response_gram(slot)
        self._gsum[: self._hi] -= g
        self._gsum[slot] = 0.0
        self._pgsum -= gram_rows(self._zp, self._zr[slot : slot + 1])[0]
        self._blocks.remove(int(self._a[slot]), slot)
        if self._dense:
            self._gram_full[slot, :] = 0.0
            self._gram_full[:, slot] = 0.0
            self._pgram_full[:, slot] = 0.0
        self._valid[slot] = False
        self._seq[slot] = -1
        self._order.popleft()
        self._free.append(slot)
        self._n -= 1
        self._marg_dirty = True

    # ------------------------------------------------------------------ blocks

    # ------------------------------------------------------------------ bandwidths

    def _due_for_refit(self) -> bool:
        if not (self._auto_c or self._auto_r):
            return False
        if self._n < self.config.min_samples_for_bandwidth:
            return False
        return self._n_at_build == 0 or self._n >= self.config.rebuild_growth * self._n_at_build

    def _estimate_bandwidths(self) -> None:
        cfg = self.config
        s = np.fromiter(self._order, dtype=np.intp, count=len(self._order))
        factor = cfg.bandwidth_scale * len(s) ** (-1.0 / (cfg.context_dim + cfg.response_dim + 4))
        if self._auto_c:
            self._h_c = np.maximum(self._c[s].std(axis=0) * factor, cfg.bandwidth_floor)
        if self._auto_r:
            self._h_r = np.maximum(self._r[s].std(axis=0) * factor, cfg.bandwidth_floor)
        # Centring keeps |x|² - 2x·y + |y|² accurate for data far from the origin.
        self._c0 = self._c[s].mean(axis=0)
        self._r0 = self._r[s].mean(axis=0)
        self._n_at_build = len(s)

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
        if self._dense:
            self._reserve_dense(hi)
        for start in range(0, hi, 512):
            stop = min(start + 512, hi)
            block = gram_rows(zr, zr[start:stop])
            block[:, ~valid] = 0.0
            self._gsum[start:stop] = block.sum(axis=1)
            if self._dense:
                self._gram_full[start:stop, :hi] = block
        self._gsum[:hi][~valid] = 0.0
        pg = gram_rows(zr, self._zp)
        pg[:, ~valid] = 0.0
        self._pgsum = pg.sum(axis=1)
        if self._dense:
            self._gram_full[:hi, :hi][:, ~valid] = 0.0
            self._gram_full[:hi, :hi][~valid, :] = 0.0
            self._pgram_full[:, :hi] = pg
        self._blocks.refill(self._zr, self._zp)
        self._marg_dirty = True
        self._flat = None

    # ------------------------------------------------------------------ estimates

    def _refresh_marginal(self) -> None:
        if not self._marg_dirty:
            return
        hi, w0 = self._hi, self.config.prior_weight
        log_norm = math.log(self._n + w0) if self._n + w0 > 0 else 0.0
        with np.errstate(divide="ignore"):
            self._log_pmarg = np.log(self._ck * self._pgsum + w0 * self._u_box) - log_norm
        self._mean_log_pmarg = float(self._log_pmarg.mean())
        if self._n:
            n_loo = self._n - 1 + w0
            self._log_marg_loo[:hi] = np.log(
                np.maximum(self._ck * (self._gsum[:hi] - 1.0) + w0 * self._u_at[:hi], _TINY)
            ) - math.log(n_loo)
            self._log_marg_loo[:hi][~self._valid[:hi]] = 0.0
        self._marg_dirty = False

    def _context_log_weights(self, context: np.ndarray) -> np.ndarray:
        hi = self._hi
        z = (np.asarray(context, dtype=float) - self._c0) / self._h_c
        e = self._e
        d2 = self._zc_sq[:hi] - 2.0 * (self._zc[:hi] @ z) + float(z @ z)
        np.multiply(np.maximum(d2, 0.0), -0.5, out=e[:hi])
        e[:hi][~self._valid[:hi]] = -np.inf
        return e

    def evaluate(self, context: np.ndarray) -> ActionStats:
        """Estimate I, H, ess and p(c, a) for every action at ``context``.

        Args:
            context: Context ``c``, shape (context_dim,).

        Returns:
            The per-action estimates.
        """
        self._refresh_marginal()
        e = self._context_log_weights(context)
        out = self._empty_stats()
        res: tuple[np.ndarray, ...] = ()
        if self._n and self._dense:
            slots = np.flatnonzero(self._valid[: self._hi])
            rows, *parts = dense_stats(
                self._scales(),
                e[slots],
                slots,
                self._a[slots],
                self._log_ka,
                self._gram_full[:, : self._hi],
                self._pgram_full,
                self._log_marg_loo[slots],
                self._u_at[slots],
            )
            res = tuple(parts)
        elif self._n:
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
        if self._n:
            for dst, src in zip(out, res, strict=True):
                dst[rows] = src
        info, entropy, ess, log_count = out
        if self._count_ka is not None and self._n:
            if self.config.pool_info:
                info = self._pooled_info(info, log_count)
            log_count = self._smooth_log_count(log_count)
        with np.errstate(divide="ignore"):
            log_n = math.log(self._n) if self._n else np.inf
        return ActionStats(
            info=info,
            entropy=entropy,
            ess=ess,
            log_count=log_count,
            log_density=log_count - log_n - self._log_vc,
            n_total=self._n,
        )

    def _pooled_info(self, info: np.ndarray, log_count: np.ndarray) -> np.ndarray:
        """I averaged over neighbouring actions, each weighted by K[a, b] (count_b + w0)."""
        assert self._count_ka is not None
        with np.errstate(over="ignore"):
            mass = np.exp(log_count) + self.config.prior_weight
        weights = self._count_ka * mass[None, :]
        pooled: np.ndarray = (weights @ info) / weights.sum(axis=1)
        return pooled

    def _smooth_log_count(self, log_count: np.ndarray) -> np.ndarray:
        """``log Σ_b K[a, b] count_b``: the counts under the density's action kernel."""
        top = float(log_count.max())
        if not np.isfinite(top):
            return log_count
        assert self._count_ka is not None
        mass = self._count_ka @ np.exp(log_count - top)
        with np.errstate(divide="ignore"):
            out: np.ndarray = np.log(mass) + top
            lost = ~np.isfinite(out)
            if np.any(lost):
                # Counts more than ~745 nats below the largest underflow in the
                # product above; redo those rows in the log domain.
                terms = np.log(self._count_ka[lost]) + log_count[None, :]
                out[lost] = np.logaddexp.reduce(terms, axis=1)
        return out

    def evaluate_action(self, context: np.ndarray, action: int) -> tuple[float, float, float]:
        """Return ``(I, H, ess)`` of one action at ``context``; equal to :meth:`evaluate`'s.

        Costs O(n_a²) with exact action matching (O(N²) with an action kernel)
        instead of a full evaluation.
        """
        self._refresh_marginal()
        e = self._context_log_weights(context)
        if self._dense:
            slots = np.arange(self._hi)
            lw = self._log_ka[action, self._a[: self._hi]] + e[: self._hi]
            gram, pgram = self._gram_full[: self._hi, : self._hi], self._pgram_full[:, : self._hi]
        elif self._blocks.n[action]:
            slots = self._blocks.members(action)
            lw = e[slots]
            gram, pgram = self._blocks.block_gram(action)
        else:
            slots = np.zeros(0, dtype=np.intp)
            lw = e[slots]
        if not lw.size or not np.any(lw > -np.inf):
            info, entropy, _, _ = self._empty_stats()
            return float(info[0]), float(entropy[0]), 0.0
        res = flat_stats(
            self._scales(),
            lw,
            np.zeros(1, dtype=np.intp),
            np.zeros(len(lw), dtype=np.intp),
            self._log_marg_loo[slots],
            self._u_at[slots],
            lambda pi: (gram @ pi, (pgram @ pi)[None, :]),
        )
        return float(res[0][0]), float(res[1][0]), float(res[2][0])

    def _scales(self) -> Scales:
        return Scales(
            ck=self._ck,
            u_box=self._u_box,
            kernel_entropy=self._kernel_entropy,
            prior_weight=self.config.prior_weight,
            mean_log_pmarg=self._mean_log_pmarg,
        )

    def _flat_layout(self) -> tuple[Layout, np.ndarray, np.ndarray]:
        """The blocks' flat layout with the marginal and prior density gathered on it."""
        if self._flat is None:
            layout = self._blocks.layout()
            idx = layout.idx
            self._flat = (layout, self._log_marg_loo[idx], self._u_at[idx])
        return self._flat

    def _empty_stats(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Values for actions without any sample: the prior alone (or nothing)."""
        if self.config.prior_weight > 0:
            info0 = float(np.mean(math.log(self._u_box) - self._log_pmarg))
            h0 = -math.log(self._u_box)
        else:
            info0, h0 = 0.0, np.nan
        return (
            np.full(N_ACTIONS, info0),
            np.full(N_ACTIONS, h0),
            np.zeros(N_ACTIONS),
            np.full(N_ACTIONS, -np.inf),
        )

    def log_conditional(self, context: np.ndarray, action: int, response: np.ndarray) -> float:
        """Return ``log p(r|c, a)`` (NaN if undefined: no data and no prior).

        Compute it before :meth:`add`-ing the observation it scores.
        """
        e = self._context_log_weights(context)
        if self._dense:
            slots = np.arange(self._hi)
            lw = self._log_ka[action, self._a[: self._hi]] + e[: self._hi]
        else:
            slots = self._blocks.members(action)
            lw = e[slots]
        w0 = self.config.prior_weight
        r = np.asarray(response, dtype=float)
        m = float(lw.max()) if lw.size else -np.inf
        zr = (r - self._r0) / self._h_r
        log_kr = self._log_ck - 0.5 * ((self._zr[slots] - zr) ** 2).sum(axis=1)
        if not np.isfinite(m):
            if w0 == 0:
                return math.nan
            u = self._prior_density(r)
            return math.log(u) if u > 0 else -math.inf
        log_count = m + math.log(float(np.exp(lw - m).sum()))
        terms = [float(np.logaddexp.reduce(lw + log_kr))]
        if w0 > 0 and self._prior_density(r) > 0:
            terms.append(math.log(w0 * self._prior_density(r)))
        log_z = float(np.logaddexp(log_count, math.log(w0))) if w0 > 0 else log_count
        return float(np.logaddexp.reduce(np.asarray(terms))) - log_z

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
            **self._blocks.state_dict(),
            "bandwidths": np.concatenate([self._h_c, self._h_r]),
            "offsets": np.concatenate([self._c0, self._r0]),
            "counters": np.asarray([self._n, self._next_seq, self._n_at_build, hi], np.int64),
        }

    @classmethod
    def from_state_dict(cls, state: dict[str, np.ndarray], config: MemoryConfig) -> KernelMemory:
        """Rebuild a memory saved by :meth:`state_dict` (same config required).

        A setting the saved config does not name (saved before it existed)
        counts as its default.
        """
        if _saved_config(str(state["config"])) != config:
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
        mem._blocks.load_state_dict(state, mem._zr, mem._zp)
        if mem._dense:
            mem.rebuild(refit=False)
            mem._gsum[:hi] = state["gram_sum"]
            mem._pgsum = state["prior_gram_sum"].copy()
        mem._marg_dirty = True
        return mem

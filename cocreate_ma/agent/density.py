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
  where ``u`` is the uniform density over the response box and ``w0 > 0`` the
  prior weight (``prior_weight``, in sample equivalents).
  An unexperienced (c, a) thus has a broad conditional and a large KL from a
  concentrated marginal: the paper's over-estimation, left to trust to temper.
* Marginal: ``p(r) = (Σ_j K_r(r - r_j) + w0 · u(r)) / (N + w0)``. Giving the
  marginal the same prior bounds the log ratio by about ``log((N + w0) / w0)``.
* ``I`` averages ``log(p(r|c,a) / p(r))`` under ``p(r|c,a)``: at the remembered
  responses (weight ``W_aj / (count + w0)`` each) and, for the prior's share
  ``w0 / (count + w0)``, on a midpoint grid of ``prior_points_per_dim ** d_r``
  points in the box. Each remembered response is scored *leave-one-out*: by the
  conditional and the marginal without itself (its own kernel and weight
  removed; the prior keeps the conditional defined). A single sample thus
  carries no evidence and agreeing samples do; scoring a response with its own
  kernel would overstate the KL by up to ``d_r / 2`` nats where it is alone.
  Report ``ess = (Σ W)² / Σ W²`` beside I.
* ``H`` uses the same weights and scoring (the held-out mean surprise, the
  natural baseline for a new response's surprise), raised where needed to the
  exact lower bound of a mixture's entropy, ``Σ_j π_j H(K_r) + π_0 log V``
  (``V`` the box volume).

The action kernel ``K_a`` has two variants, each a back-end of its own behind
the :class:`Memory` protocol; ``MemoryConfig.variant`` names it and
``KernelMemory(config)`` makes it:

* **Pooled** (:mod:`cocreate_ma.agent.memory.pooled`, ``variant="pooled"``):
  the conditional matches the action exactly, so I and H of action ``a`` use
  only its own samples; an action kernel of ``density_action_bandwidth`` smooths
  the per-action counts behind ``p(c, a)`` and trust,
  ``count(c, a) = Σ_b K[a, b] count_b(c)``, and with ``pool_info`` each
  action's I is averaged over the actions under that kernel, weighted by
  ``K[a, b] (count_b + w0)``. Averaging KLs is not the KL of the averaged
  conditional: where neighbours answer differently it says "predictable" where
  the joint kernel says "mixed". A decision costs O(N d_c + Σ_a n_a²).
* **Joint** (:mod:`cocreate_ma.agent.memory.joint`, ``variant="joint"``, the
  default): a Gaussian of ``action_bandwidth`` over the actions' grid postures
  in the conditional and in ``p(c, a)`` alike, as the paper's kernels sit in
  the joint (c, a, r) space; an action near a contingent one inherits some of
  its I. It needs a dense Gram matrix of all samples: O(N² + 125² N) per
  decision, ``capacity`` at most 6000.

Eviction: when ``capacity`` samples are held, adding one first drops the oldest.
"""

from __future__ import annotations

from typing import Protocol, runtime_checkable

import numpy as np

from cocreate_ma.agent.memory.config import ActionStats, MemoryConfig
from cocreate_ma.agent.memory.store import KernelMemory

__all__ = ["ActionStats", "KernelMemory", "Memory", "MemoryConfig"]


@runtime_checkable
class Memory(Protocol):
    """What the agent needs of a kernel memory; every back-end provides it."""

    config: MemoryConfig

    def __len__(self) -> int:
        """Number of samples held."""
        ...

    @property
    def bandwidths(self) -> tuple[np.ndarray, np.ndarray]:
        """The current (context, response) bandwidths."""
        ...

    def samples(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The remembered (contexts, actions, responses), oldest first."""
        ...

    def add(self, context: np.ndarray, action: int, response: np.ndarray) -> None:
        """Remember one sample (dropping the oldest when full)."""
        ...

    def evaluate(self, context: np.ndarray) -> ActionStats:
        """I, H, ess and p(c, a) of every action at ``context``."""
        ...

    def evaluate_action(self, context: np.ndarray, action: int) -> tuple[float, float, float]:
        """``(I, H, ess)`` of one action at ``context`` (its own I, not pooled)."""
        ...

    def surprise(self, context: np.ndarray, action: int, response: np.ndarray) -> float:
        """``-log p(r|c, a)`` of an observed response, before it is added."""
        ...

    def state_dict(self) -> dict[str, np.ndarray]:
        """The full state as numpy arrays (``KernelMemory.from_state_dict`` reloads it)."""
        ...

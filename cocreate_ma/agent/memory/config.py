"""Settings of a kernel memory and the per-action estimates it returns."""

from __future__ import annotations

import ast
import dataclasses
import math
import re
from dataclasses import dataclass

import numpy as np

__all__ = ["ActionStats", "MemoryConfig", "saved_config"]

#: Most samples the joint variant holds: its Gram matrix is dense, O(N²) memory.
JOINT_MAX_CAPACITY = 4096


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
            equivalents (must be > 0: leave-one-out needs it).
        prior_points_per_dim: Midpoint-grid points per response dimension used to
            integrate over the prior's share.
        action_bandwidth: Action kernel bandwidth in posture units (0: exact match)
            of the conditional p(r|c, a), hence of I and H.
        density_action_bandwidth: Action kernel bandwidth of the density p(c, a)
            alone (``ActionStats.log_count``, behind trust), with an exact-match
            conditional; ``None``: the conditional's kernel (see :mod:`cocreate_ma.agent.density`).
        pool_info: With ``density_action_bandwidth``, report each action's I
            averaged over the actions under that kernel, each weighted by
            ``K[a, b] (count_b + w0)`` (see :mod:`cocreate_ma.agent.density`).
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
        if self.action_bandwidth > 0 and self.capacity > JOINT_MAX_CAPACITY:
            raise ValueError(
                f"action_bandwidth > 0 needs capacity <= {JOINT_MAX_CAPACITY} (got {self.capacity})"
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
        info: ``I(c, a; R)`` in nats (leave-one-out estimate, see :mod:`cocreate_ma.agent.density`).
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


def saved_config(text: str) -> MemoryConfig | None:
    """The :class:`MemoryConfig` whose ``repr`` is ``text`` (None if it is not one)."""
    try:
        # repr writes infinity as a bare name, which literal_eval refuses; only
        # the bare name is replaced (a plain replace also hit "pool_info").
        call = ast.parse(re.sub(r"\binf\b", "1e999", text), mode="eval").body
        if not (isinstance(call, ast.Call) and getattr(call.func, "id", "") == "MemoryConfig"):
            return None
        known = {f.name for f in dataclasses.fields(MemoryConfig)}
        values = {k.arg: ast.literal_eval(k.value) for k in call.keywords if k.arg in known}
        return MemoryConfig(**values)
    except (SyntaxError, ValueError, TypeError):
        return None

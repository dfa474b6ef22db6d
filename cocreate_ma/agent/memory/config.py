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
_POOLED_DENSITY_BANDWIDTH = 0.1


@dataclass(frozen=True)
class MemoryConfig:
    """Settings of one kernel memory.

    The defaults are the pooled variant: an exact-match conditional, an action
    kernel of 0.1 on ``p(c, a)`` and I pooled under it. ``action_bandwidth > 0``
    names the one alternative, the joint variant (the action kernel in the
    conditional and the density alike, at most 4096 samples); the pooled
    variant's ``density_action_bandwidth`` and ``pool_info`` do not apply to it:
    left at their defaults, they are stored as ``None`` and ``False`` (so that
    configs of the joint variant compare equal), and any other density kernel
    is an error. See
    :mod:`cocreate_ma.agent.density`.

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
        action_bandwidth: The joint variant's action kernel bandwidth in posture
            units, in the conditional p(r|c, a) (hence I and H) and in p(c, a);
            0 is the pooled variant.
        density_action_bandwidth: The pooled variant's action kernel bandwidth
            of the density p(c, a) alone (``ActionStats.log_count``, behind
            trust); 0 or ``None``: exact match there too.
        pool_info: The pooled variant reports each action's I averaged over the
            actions under the density's kernel, each weighted by
            ``K[a, b] (count_b + w0)`` (no effect without that kernel).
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
    density_action_bandwidth: float | None = _POOLED_DENSITY_BANDWIDTH
    pool_info: bool = True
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
            # The joint variant: the pooled variant's settings do not apply;
            # only their defaults (or None / False) are accepted, and stored
            # as None / False.
            if self.density_action_bandwidth not in (None, _POOLED_DENSITY_BANDWIDTH):
                raise ValueError(
                    "density_action_bandwidth belongs to the pooled variant (an exact-match"
                    " conditional); the joint variant (action_bandwidth > 0) smooths p(c, a)"
                    " with its own kernel: leave density_action_bandwidth unset"
                )
            object.__setattr__(self, "density_action_bandwidth", None)
            object.__setattr__(self, "pool_info", False)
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

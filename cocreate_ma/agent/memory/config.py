"""Settings of a kernel memory, its variants by name, and the per-action estimates it returns."""

from __future__ import annotations

import ast
import dataclasses
import math
import re
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

__all__ = [
    "DEFAULT_MEMORY",
    "MEMORY_VARIANTS",
    "VARIANTS",
    "ActionStats",
    "MemoryConfig",
    "from_saved",
    "saved_config",
]

#: The memory variants by name; each is a back-end
#: (:mod:`cocreate_ma.agent.memory.joint`, :mod:`cocreate_ma.agent.memory.pooled`).
VARIANTS = ("joint", "pooled")
#: Most samples the joint variant holds: its Gram matrix is dense, O(N²) memory
#: (8 N² bytes: 288 MB at 6 000).
JOINT_MAX_CAPACITY = 6000
#: The joint variant's action kernel unless told otherwise.
_JOINT_ACTION_BANDWIDTH = 0.1


@dataclass(frozen=True)
class MemoryConfig:
    """Settings of one kernel memory.

    ``variant`` names the back-end. ``"joint"``, the default and the agent's:
    an action kernel of ``action_bandwidth`` in the conditional and the
    density alike, at most 6000 samples. ``"pooled"``: an exact-match
    conditional, with ``density_action_bandwidth`` and ``pool_info`` its own
    settings (off by default; the pooled variant as the agent uses it,
    ``MEMORY_VARIANTS["pooled"]``, turns them on). A variant's own settings
    do not apply to the other: the joint variant refuses the pooled one's
    turned on, and the pooled variant stores ``action_bandwidth`` as 0 (no
    action kernel in its conditional), refusing any value but 0 and the
    default. The other defaults are the joint variant's as the agent uses
    it. See :mod:`cocreate_ma.agent.density`.

    Attributes:
        variant: The back-end, one of :data:`VARIANTS`.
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
            units (> 0), in the conditional p(r|c, a) (hence I and H) and in
            p(c, a); the pooled variant's is 0.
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

    variant: str = "joint"
    context_dim: int = 6
    response_dim: int = 3
    capacity: int = 5000
    response_low: float | tuple[float, ...] = 0.0
    response_high: float | tuple[float, ...] = 1.0
    prior_weight: float = 1.0
    prior_points_per_dim: int = 3
    action_bandwidth: float = _JOINT_ACTION_BANDWIDTH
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
        if self.variant not in VARIANTS:
            raise ValueError(f"variant must be one of {VARIANTS}, got {self.variant!r}")
        if not (math.isfinite(self.prior_weight) and self.prior_weight > 0):
            raise ValueError(
                "prior_weight must be finite and > 0 (leave-one-out needs it),"
                f" got {self.prior_weight}"
            )
        if self.context_dim < 1 or self.response_dim < 1:
            raise ValueError("context_dim and response_dim must be at least 1")
        if self.capacity < 1:
            raise ValueError("capacity must be at least 1")
        if not (math.isfinite(self.action_bandwidth) and self.action_bandwidth >= 0):
            raise ValueError(
                f"action_bandwidth must be finite and >= 0, got {self.action_bandwidth}"
            )
        if self.density_action_bandwidth is not None:
            dab = self.density_action_bandwidth
            if not (math.isfinite(dab) and dab >= 0):
                raise ValueError(f"density_action_bandwidth must be finite and >= 0, got {dab}")
        if self.variant == "joint":
            self._check_joint()
        elif self.action_bandwidth not in (0.0, _JOINT_ACTION_BANDWIDTH):
            raise ValueError(
                "action_bandwidth belongs to the joint variant; the pooled variant's"
                " conditional matches the action exactly: leave action_bandwidth unset"
            )
        else:
            # Stored as what it is in the pooled variant, so that its configs
            # compare equal.
            object.__setattr__(self, "action_bandwidth", 0.0)
        low = np.broadcast_to(np.asarray(self.response_low, float), (self.response_dim,))
        high = np.broadcast_to(np.asarray(self.response_high, float), (self.response_dim,))
        if np.any(high <= low):
            raise ValueError("response_high must exceed response_low in every dimension")
        if self.bandwidth_floor <= 0 or self.initial_bandwidth <= 0:
            raise ValueError("bandwidth_floor and initial_bandwidth must be positive")
        if self.rebuild_growth <= 1.0:
            raise ValueError("rebuild_growth must exceed 1")

    def _check_joint(self) -> None:
        if not self.action_bandwidth > 0:
            raise ValueError(
                "the joint variant needs action_bandwidth > 0; an exact-match conditional"
                ' is the pooled variant (variant="pooled")'
            )
        if self.capacity > JOINT_MAX_CAPACITY:
            raise ValueError(
                f"the joint variant needs capacity <= {JOINT_MAX_CAPACITY} (got {self.capacity})"
            )
        pooled_only = [
            key
            for key, on in (
                ("density_action_bandwidth", self.density_action_bandwidth is not None),
                ("pool_info", self.pool_info),
            )
            if on
        ]
        if pooled_only:
            raise ValueError(
                f"{pooled_only[0]} belongs to the pooled variant (an exact-match conditional);"
                " the joint variant smooths p(c, a) with its own kernel: leave it unset"
            )


#: The memory variants by name, as the agent uses them (dimensions and response
#: boxes come from each rule). ``"joint"`` (the default, :class:`MemoryConfig`'s
#: defaults, the paper's model): the action kernel of 0.1 posture units sits in
#: the joint (c, a, r) space, in the conditional as in p(c, a), as the paper's
#: kernels do; its dense Gram matrices limit it to 5000 samples (60 simulated
#: minutes at 1.3 observations a second). ``"pooled"``,
#: the fast variant: exact action match in the conditional p(r|c, a), the same
#: action kernel on p(c, a) alone (behind trust), and each action's I pooled
#: over its neighbours under that kernel; it decides in about a millisecond at
#: 5 000 samples and holds 20 000.
MEMORY_VARIANTS: dict[str, MemoryConfig] = {
    "pooled": MemoryConfig(
        variant="pooled", capacity=20_000, density_action_bandwidth=0.1, pool_info=True
    ),
    "joint": MemoryConfig(),
}
#: The memory variant of an agent that names none.
DEFAULT_MEMORY = MemoryConfig().variant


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


#: What a config saved before configs named their variant meant by a setting
#: it left out: the defaults were then the pooled variant's.
_UNNAMED_DEFAULTS: dict[str, Any] = {
    "capacity": 20_000,
    "action_bandwidth": 0.0,
    "density_action_bandwidth": 0.1,
    "pool_info": True,
}


def from_saved(fields: Mapping[str, Any]) -> MemoryConfig:
    """The :class:`MemoryConfig` of saved settings (a checkpoint's), by name.

    A setting the saved config does not name (saved before it existed)
    counts as its default. A config saved before configs named their variant
    is read as it then behaved: the joint variant if ``action_bandwidth > 0``
    (which ignored the pooled variant's settings), else the pooled one, with
    that time's defaults for what it leaves out.

    Raises:
        ValueError, TypeError: The settings are not a valid config.
    """
    values = dict(fields)
    if "variant" not in values:
        values = {**_UNNAMED_DEFAULTS, **values}
        if values["action_bandwidth"] > 0:
            values.update(variant="joint", density_action_bandwidth=None, pool_info=False)
        else:
            values["variant"] = "pooled"
    return MemoryConfig(**values)


def saved_config(text: str) -> MemoryConfig | None:
    """The :class:`MemoryConfig` whose ``repr`` is ``text`` (None if it is not one).

    Settings it names that no longer exist are ignored; see :func:`from_saved`.
    """
    try:
        # repr writes infinity as a bare name, which literal_eval refuses; only
        # the bare name is replaced (a plain replace also hit "pool_info").
        call = ast.parse(re.sub(r"\binf\b", "1e999", text), mode="eval").body
        if not (isinstance(call, ast.Call) and getattr(call.func, "id", "") == "MemoryConfig"):
            return None
        known = {f.name for f in dataclasses.fields(MemoryConfig)}
        values = {k.arg: ast.literal_eval(k.value) for k in call.keywords if k.arg in known}
        return from_saved(values)
    except (SyntaxError, ValueError, TypeError):
        return None

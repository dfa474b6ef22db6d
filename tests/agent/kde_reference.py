"""Plain, loop-by-loop reference for the kernel memory's estimates (tests and benchmarks).

Every quantity is written literally from the paper's eq. (3) with normalised
Gaussian kernels, the prior and the leave-one-out scoring of
:mod:`cocreate_ma.agent.density`, one Python loop per sum. It is slow
(O(125 N²) Python steps) and meant for small N.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence

import numpy as np

from cocreate_ma.agent.actions import N_ACTIONS, action_kernel

__all__ = ["reference_stats"]


def _gauss(x: np.ndarray, mean: np.ndarray, h: np.ndarray) -> float:
    """Product of 1-D normal densities N(x_k; mean_k, h_k²)."""
    out = 1.0
    for xk, mk, hk in zip(x, mean, h, strict=True):
        out *= math.exp(-0.5 * ((xk - mk) / hk) ** 2) / (math.sqrt(2.0 * math.pi) * hk)
    return out


def reference_stats(
    contexts: np.ndarray,
    actions: np.ndarray,
    responses: np.ndarray,
    context: np.ndarray,
    h_c: np.ndarray,
    h_r: np.ndarray,
    *,
    prior_weight: float = 1.0,
    low: float = 0.0,
    high: float = 1.0,
    prior_points_per_dim: int = 3,
    action_bandwidth: float = 0.0,
    only: Sequence[int] | None = None,
    pool_bandwidth: float = 0.0,
) -> dict[str, np.ndarray]:
    """Return info, entropy, ess, log_count and log_density per action, computed naively.

    Each remembered response is scored by the conditional and the marginal
    without itself (leave-one-out). The entropy is raised to the mixture bound
    ``Σ_j π_j H(K_j) + π_0 H(u)`` where it falls below it.

    Args:
        contexts: (N, d_c) remembered contexts.
        actions: (N,) remembered action indices.
        responses: (N, d_r) remembered responses.
        context: The query context, (d_c,).
        h_c: Context bandwidths, (d_c,).
        h_r: Response bandwidths, (d_r,).
        prior_weight: Weight of the uniform prior pseudo-observation.
        low: Response box lower bound (same in every dimension).
        high: Response box upper bound.
        prior_points_per_dim: Midpoint-grid points per response dimension.
        action_bandwidth: Action kernel bandwidth (0: exact match).
        only: Compute these actions only (the others are left at 0); not
            with ``pool_bandwidth``, which needs every action.
        pool_bandwidth: With an exact-match conditional (``action_bandwidth``
            0), the pooled variant's action kernel: ``log_count`` and
            ``log_density`` become ``log Σ_b K[a, b] count_b`` and its density,
            and I the average of the actions' I weighted by
            ``K[a, b] (count_b + w0)``.
    """
    n, d_r = responses.shape
    ka = action_kernel(action_bandwidth)
    w0 = prior_weight
    u_box = 1.0 / (high - low) ** d_r
    grid = [
        low + (k + 0.5) / prior_points_per_dim * (high - low) for k in range(prior_points_per_dim)
    ]
    prior_pts = [np.asarray(p) for p in itertools.product(grid, repeat=d_r)]
    v_c = math.prod(math.sqrt(2.0 * math.pi) * h for h in h_c)

    def u(r: np.ndarray) -> float:
        return u_box if all(low <= x <= high for x in r) else 0.0

    def marginal(r: np.ndarray, skip: int = -1) -> float:
        total = sum(_gauss(r, responses[j], h_r) for j in range(n) if j != skip)
        return float((total + w0 * u(r)) / (n - (skip >= 0) + w0))

    kc = [_gauss(context, contexts[j], h_c) for j in range(n)]
    fields = ("info", "entropy", "ess", "log_count", "log_density")
    out = {k: np.zeros(N_ACTIONS) for k in fields}
    counts = np.zeros(N_ACTIONS)
    for a in range(N_ACTIONS) if only is None else only:
        kca = [ka[a, actions[j]] * kc[j] for j in range(n)]
        p_ca = sum(kca) / n
        count = n * p_ca * v_c
        weights = [w * v_c for w in kca]

        def conditional(
            r: np.ndarray,
            skip: int = -1,
            kca: list[float] = kca,
            count: float = count,
        ) -> float:
            p_car = sum(kca[j] * _gauss(r, responses[j], h_r) for j in range(n) if j != skip) / n
            own = kca[skip] * v_c if skip >= 0 else 0.0
            return float(n * p_car * v_c + w0 * u(r)) / (count - own + w0)

        info = entropy = 0.0
        for j in range(n):
            pi = weights[j] / (count + w0) if count + w0 > 0 else 0.0
            if pi > 0:
                cond = conditional(responses[j], j)
                info += pi * math.log(cond / marginal(responses[j], j))
                entropy -= pi * math.log(cond)
        if w0 > 0:
            pi0 = w0 / (count + w0) / len(prior_pts)
            for r in prior_pts:
                info += pi0 * math.log(conditional(r) / marginal(r))
                entropy -= pi0 * math.log(conditional(r))
        out["info"][a] = info
        pi0_total = w0 / (count + w0) if count + w0 > 0 else 0.0
        h_kernel = sum(0.5 * math.log(2.0 * math.pi * math.e * h * h) for h in h_r)
        bound = (1.0 - pi0_total) * h_kernel + pi0_total * math.log(1.0 / u_box)
        entropy = max(entropy, bound)
        out["entropy"][a] = entropy if (w0 > 0 or count > 0) else math.nan
        out["ess"][a] = sum(weights) ** 2 / sum(w * w for w in weights) if count > 0 else 0.0
        out["log_density"][a] = math.log(p_ca) if p_ca > 0 else -math.inf
        counts[a] = count
    with np.errstate(divide="ignore"):
        out["log_count"] = np.log(counts)
    if pool_bandwidth:
        kp = action_kernel(pool_bandwidth)
        smoothed = kp @ counts
        pool_w = kp * (counts + w0)[None, :]
        out["info"] = (pool_w @ out["info"]) / pool_w.sum(axis=1)
        with np.errstate(divide="ignore"):
            out["log_count"] = np.log(smoothed)
            out["log_density"] = np.log(smoothed / (n * v_c))
    return out

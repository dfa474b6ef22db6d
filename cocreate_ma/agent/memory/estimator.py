"""The estimator arithmetic of the kernel memory's back-ends.

Pure numpy functions from context log weights and cached Gram products to the
per-action estimates (I, H, ess, log count); the definitions are in
:mod:`cocreate_ma.agent.density`. Two layouts feed them: the exact-match blocks
of the pooled variant (rows of padded per-action entries laid end to end,
summed by segment) and the joint variant's dense form (a 2-D array of all
actions by all samples).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from cocreate_ma.agent import kernels as fx

__all__ = ["Scales", "dense_stats", "finish", "flat_stats", "normalise", "with_prior"]

_TINY = 1e-300


@dataclass(frozen=True)
class Scales:
    """The constants of one memory state that the estimates need.

    Attributes:
        ck: Response kernel normaliser ``1 / ((2π)^(d_r/2) Π h_r)``.
        u_box: Uniform prior density over the response box.
        kernel_entropy: Entropy of one response kernel.
        prior_weight: Prior weight ``w0`` in sample equivalents.
        mean_log_pmarg: Mean log marginal at the prior quadrature points.
    """

    ck: float
    u_box: float
    kernel_entropy: float
    prior_weight: float
    mean_log_pmarg: float


def flat_stats(
    s: Scales,
    lw: np.ndarray,
    starts: np.ndarray,
    row_of: np.ndarray,
    log_marg_loo: np.ndarray,
    u_at: np.ndarray,
    apply_gram: Callable[[np.ndarray], tuple[np.ndarray, np.ndarray]],
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Indices for rows of flat log weights ``lw``; each row has a finite entry.

    Args:
        s: The memory's constants.
        lw: (T,) log context weights (sample equivalents), rows end to end.
        starts: (R,) offset of each row.
        row_of: (T,) row of each entry.
        log_marg_loo: (T,) ``log p(r)`` at each entry's response without its own kernel.
        u_at: (T,) prior density at each entry's response.
        apply_gram: Maps weights ``π`` (T,) to (Gram @ π per row, flat;
            prior-point Gram @ π, (R, M)).
    """
    m = np.maximum.reduceat(lw, starts)
    u = fx.exp(lw - m[row_of])
    total = np.add.reduceat(u, starts)
    log_count = m + fx.log(total)
    ess = total**2 / np.add.reduceat(u * u, starts)
    pi0, scale = normalise(s, m, log_count, total)
    pi = u * scale[row_of]
    q, qp = apply_gram(pi)
    info, entropy = finish(
        s,
        pi,
        pi0,
        pi0[row_of],
        q,
        qp,
        log_marg_loo,
        u_at,
        lambda x: np.add.reduceat(x, starts),
    )
    return info, entropy, ess, log_count


def normalise(
    s: Scales, m: np.ndarray, log_count: np.ndarray, total: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Prior share ``π_0`` and the factor from row-max-shifted weights to ``π``."""
    w0 = s.prior_weight
    if w0 > 0:
        log_z = fx.logaddexp(log_count, fx.log(w0))
        return fx.exp(fx.log(w0) - log_z), fx.exp(m - log_z)
    return np.zeros(len(m)), 1.0 / total


def finish(
    s: Scales,
    pi: np.ndarray,
    pi0: np.ndarray,
    pi0_at: np.ndarray,
    q: np.ndarray,
    qp: np.ndarray,
    log_marg: np.ndarray,
    u_at: np.ndarray,
    reduce: Callable[[np.ndarray], np.ndarray],
) -> tuple[np.ndarray, np.ndarray]:
    """I and H from weights ``π`` and unnormalised Gram products ``q``, ``qp``.

    ``pi0_at`` is ``π_0`` broadcast to ``π``'s entries, ``reduce`` sums each
    row's entries; ``log_marg`` is the leave-one-out marginal.
    """
    w0 = s.prior_weight
    q *= s.ck
    if w0 > 0:
        q += pi0_at * u_at
    # Without entry i: drop its own kernel (Gram diagonal 1) and weight.
    q -= s.ck * pi
    q /= np.maximum(1.0 - pi, _TINY)
    # A zero weight meets a zero density only where the product must be 0.
    log_q = fx.log(np.maximum(q, _TINY))
    s_q = reduce(pi * log_q)
    return with_prior(s, pi0, qp, s_q, reduce(pi * log_marg))


def with_prior(
    s: Scales, pi0: np.ndarray, qp: np.ndarray, s_q: np.ndarray, s_m: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """I and H from the rows' sample sums ``Σ π log q``, ``Σ π log_marg`` and the prior's part."""
    w0 = s.prior_weight
    info = s_q - s_m
    entropy = -s_q
    if w0 > 0:
        qp *= s.ck
        qp += pi0[:, None] * s.u_box
        mean_log_qp = np.add.reduce(fx.log(qp), axis=1) / qp.shape[1]
        info += pi0 * (mean_log_qp - s.mean_log_pmarg)
        entropy -= pi0 * mean_log_qp
    # The entropy of a mixture is at least the weighted entropies of its
    # components.
    h_k = s.kernel_entropy
    entropy = np.maximum(entropy, h_k + pi0 * (-fx.log(s.u_box) - h_k))
    return info, entropy


def dense_stats(
    s: Scales,
    z: np.ndarray,
    zc: np.ndarray,
    zc_sq: np.ndarray,
    slots: np.ndarray,
    a: np.ndarray,
    log_ka: np.ndarray,
    tiles: np.ndarray,
    hi: int,
    pgram: np.ndarray,
    log_marg: np.ndarray,
    u_at: np.ndarray,
    axis_k: np.ndarray,
    empty: tuple[float, float],
    only: int | None = None,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """I, H, ess, log count of every action with an action kernel, in O(N² + 125 · 15 N).

    The weight of sample j for action a factorises as ``K_a[a, a_j] · w_j``,
    so ``Σ_j π_aj G_ij = s_a Σ_b A[a, b] SG[b, i]`` with the per-block sums
    ``SG[b, i] = Σ_{j in b} w_j G_ij`` (one pass over the tiled response Gram,
    each ``j`` in ascending order). Shifts per block (``w_j ≤ 1``) and per row
    (``A ≤ 1``) keep every weight in the log domain's range. ``Σ_b A[a, b]
    SG[b, i]`` is taken axis by axis (``K = K1 ⊗ K1 ⊗ K1``: ``exp(M - m_a)
    Σ_b K[a, b] (exp(m_b - M) SG[b])`` for the largest block maximum ``M``)
    where every row's ``M - m_a`` is at most 600, so that a row's largest
    term stays a normal number; otherwise as the 125 x B product. The prior's
    part is :func:`with_prior`'s. All of it is one compiled pass,
    :func:`~cocreate_ma.agent.kernels.joint.joint_pass`.

    Args:
        s: The memory's constants.
        z: (d_c,) the context, whitened.
        zc: (≥ hi, d_c) the whitened contexts by slot.
        zc_sq: (≥ hi,) their squared norms.
        slots: (n,) the valid slots (rows and columns of the Gram matrix), ascending.
        a: (≥ hi,) actions by slot.
        log_ka: (125, 125) log action kernel.
        tiles: The response Gram as its lower triangle's tiles
            (:func:`~cocreate_ma.agent.kernels.tiled_block_sums`).
        hi: Slots in use.
        pgram: (hi, M) prior-point Gram by slot (a row per slot).
        log_marg: (≥ hi,) the leave-one-out log marginal by slot.
        u_at: (≥ hi,) prior density at each slot's response.
        axis_k: (5, 5) the action kernel's factor per grid axis
            (:func:`~cocreate_ma.agent.actions.axis_kernel`).
        empty: ``(I, H)`` of an action without samples.
        only: Compute this action's row alone (in O(N² + 125 N)); every value
            of a row is computed as for all rows, so its bits are the same.
    """
    consts = (s.ck, s.prior_weight, s.u_box, s.mean_log_pmarg, s.kernel_entropy)
    out = fx.joint_pass(
        z,
        zc,
        zc_sq,
        slots,
        a,
        log_ka,
        tiles,
        hi,
        pgram,
        log_marg,
        u_at,
        axis_k,
        only,
        consts,
        empty,
    )
    return out[0], out[1], out[2], out[3]

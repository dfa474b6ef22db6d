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
from cocreate_ma.agent.actions import N_ACTIONS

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


def _block_margins(
    ev: np.ndarray, acts: np.ndarray, log_ka: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Per-block maxima and the action kernel rows shifted by each row's maximum.

    Returns ``(m_b, blocks, big, rows, m_rows)``: ``m_b`` (125,) the largest log
    weight per block, ``blocks`` the non-empty ones, ``big`` (125, B) ``log K_a +
    m_b``, ``rows`` the actions with a finite maximum ``m_rows``.
    """
    m_b = np.full(N_ACTIONS, -np.inf)
    np.maximum.at(m_b, acts, ev)
    blocks = np.flatnonzero(m_b > -np.inf)
    big = log_ka[:, blocks] + m_b[blocks]
    m_rows = np.maximum.reduce(big, axis=1, initial=-np.inf)
    rows = np.flatnonzero(m_rows > -np.inf)
    return m_b, blocks, big, rows, m_rows[rows]


#: Widest range of the rows' shifts ``M - m_a`` that the product axis by axis takes.
_GRID_RANGE = 600.0


def _grid_coefficients(
    axis_k: np.ndarray, m_b: np.ndarray, rows: np.ndarray, m_rows: np.ndarray, top: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The three passes' coefficients of ``Σ_b exp(log K[a, b] + m_b - m_a) SG[b]``.

    With ``K = K1 ⊗ K1 ⊗ K1`` that is ``exp(M - m_a) Σ_b K[a, b] (exp(m_b - M)
    SG[b])`` for the largest block maximum ``M`` (``top``): the block factors
    go into the first pass, the row factors into the last. With every
    ``M - m_a ≤`` :data:`_GRID_RANGE`, a row's largest term (its block ``b*``
    has ``m_b* ≥ m_a``) stays a normal number, and a block that underflows
    (``m_b < M - 708``) has terms below e^-108 of it, far below the sum's
    rounding.
    """
    finite = m_b > -np.inf
    s_b = np.zeros(N_ACTIONS)
    s_b[finite] = fx.exp(m_b[finite] - top)
    t_a = np.zeros(N_ACTIONS)
    t_a[rows] = fx.exp(top - m_rows)
    r = np.arange(N_ACTIONS)
    d = np.arange(5)
    c3 = axis_k[(r % 5)[:, None], d] * s_b[(r - r % 5)[:, None] + d]
    c2 = axis_k[((r // 5) % 5)[:, None], d]
    c1 = axis_k[(r // 25)[:, None], d] * t_a[:, None]
    return c3, c2, c1


def dense_stats(
    s: Scales,
    ev: np.ndarray,
    slots: np.ndarray,
    acts: np.ndarray,
    log_ka: np.ndarray,
    gram_sums: Callable[[np.ndarray, np.ndarray, np.ndarray], np.ndarray],
    pgram: np.ndarray,
    log_marg: np.ndarray,
    u_at: np.ndarray,
    axis_k: np.ndarray,
    only: int | None = None,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Rows, I, H, ess, log count with an action kernel, in O(N² + 125² N).

    The O(N²) part is one sparse-times-dense product over the Gram rows.
    ``Σ_b A[a, b] SG[b, i]`` is taken axis by axis (:func:`_grid_coefficients`).

    The weight of sample j for action a factorises as ``K_a[a, a_j] · w_j``,
    so ``Σ_j π_aj G_ij = s_a Σ_b A[a, b] SG[b, i]`` with the per-block sums
    ``SG[b, i] = Σ_{j in b} w_j G_ij``. Shifts per block (``w_j ≤ 1``) and per
    row (``A ≤ 1``) keep every weight in the log domain's range.

    Args:
        s: The memory's constants.
        ev: (n,) log context weights of the valid samples.
        slots: (n,) their slots (rows and columns of the Gram matrix).
        acts: (n,) their actions.
        log_ka: (125, 125) log action kernel.
        gram_sums: Maps ``(acts, slots, w)`` to the block sums ``SG`` (125, ≥ n):
            ``SG[b, k] = Σ_{j: acts_j = b} w_j G[slots_j, slots_k]``, the ``j``
            in ascending order (one pass over the response Gram); columns
            beyond n are ignored.
        pgram: (≥ max slot + 1, M) prior-point Gram by slot (a row per slot).
        log_marg: (n,) the leave-one-out log marginal of the valid samples.
        u_at: (n,) prior density at their responses.
        axis_k: (5, 5) the action kernel's factor per grid axis
            (:func:`~cocreate_ma.agent.actions.axis_kernel`).
        only: Compute this action's row alone (in O(N² + 125 N)); every value
            of a row is computed as for all rows, so its bits are the same.
    """
    m_b, blocks, big, rows, m_rows = _block_margins(ev, acts, log_ka)
    # Decided on all rows, so that one row alone takes the same path.
    top = float(m_b[blocks].max())
    by_axis = len(rows) > 0 and top - float(m_rows.min()) <= _GRID_RANGE
    if only is not None:
        keep = rows == only
        rows, m_rows = rows[keep], m_rows[keep]
    col = np.full(N_ACTIONS, -1, dtype=np.intp)
    col[blocks] = np.arange(len(blocks))
    cols = col[acts]
    w = fx.exp(ev - m_b[acts])
    a_mat = fx.exp(big[rows] - m_rows[:, None])
    u_sum = np.bincount(cols, weights=w, minlength=len(blocks))
    u_sq = np.bincount(cols, weights=w * w, minlength=len(blocks))
    total = fx.matvec(a_mat, u_sum)
    log_count = m_rows + fx.log(total)
    ess = total**2 / fx.matvec(a_mat * a_mat, u_sq)
    pi0, scale = normalise(s, m_rows, log_count, total)
    # SG = W @ G for the (block x slot) weights W, by action (125 rows, empty
    # blocks 0) for the product axis by axis.
    sg = gram_sums(acts, slots, w)
    sgp = fx.weighted_row_sums(cols, slots, w, pgram, len(blocks))
    qp = scale[:, None] * fx.matmul(a_mat, sgp)
    if by_axis:
        q = fx.grid_product(*_grid_coefficients(axis_k, m_b, rows, m_rows, top), sg)
        q_rows = rows
    else:
        # Shifts too far apart for one common scale: the 125 x B product.
        q, q_rows = fx.matmul(a_mat, sg[blocks]), np.arange(len(rows))
    s_q, s_m = fx.loo_row_sums(
        q,
        scale,
        a_mat,
        cols,
        w,
        pi0,
        u_at,
        log_marg,
        s.ck,
        q_rows,
    )
    info, entropy = with_prior(s, pi0, qp, s_q, s_m)
    return rows, info, entropy, ess, log_count

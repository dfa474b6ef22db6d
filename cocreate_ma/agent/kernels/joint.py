"""The joint memory's whole pass over its samples for one context, in one compiled call.

:func:`joint_pass` is what :func:`~cocreate_ma.agent.memory.estimator.dense_stats`
computes up to the prior's part: the per-block maxima, the shifted context and
action-kernel weights, the counts, the normalisation, the block sums over the
tiled Gram (:func:`~cocreate_ma.agent.kernels.tiles.tiled_block_sums`), the
prior points' products, the action kernel's product (axis by axis, or the
125 x B product) and the rows' ordered sums
(:func:`~cocreate_ma.agent.kernels.rows.loo_row_sums`). Every value is the
one the step-by-step form computes: the same element-wise kernels
(``_exp_flat``, ``_log_flat`` and their scalar forms), each sum over the same
terms in the same order (``np.bincount``'s sums run over the samples in
order, as here). One call instead of some forty numpy and compiled calls is
what a decision costs at a few hundred samples.
"""

from __future__ import annotations

import math

import numpy as np

from cocreate_ma.agent.kernels.elementwise import (
    _POW2,
    _bits,
    _exp_flat,
    _log1,
    _log_flat,
    _logaddexp1,
)
from cocreate_ma.agent.kernels.grid import _grid_product
from cocreate_ma.agent.kernels.jit import inline, jit
from cocreate_ma.agent.kernels.products import _NARROW, _matmul, _matmul_narrow, _matvec, _row_sums
from cocreate_ma.agent.kernels.rows import _rows
from cocreate_ma.agent.kernels.tiles import TILE, _block_sums

__all__ = ["joint_pass"]

_A = 125
#: Widest range of the rows' shifts ``M - m_a`` that the product axis by axis takes.
GRID_RANGE = 600.0


@inline
def _max(acc: float, x: float) -> float:
    # numpy's maximum: the first unless it is smaller (a NaN stays, or comes in).
    return acc if (acc >= x or acc != acc) else x


@jit
def _matmul_any(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    # fx.matmul: either kernel gives the same bits; the faster by b's width.
    out = np.empty((a.shape[0], b.shape[1]))
    if b.shape[1] < _NARROW:
        _matmul_narrow(a, b, out)
    else:
        _matmul(a, b, out)
    return out


@jit
def _pass(
    e: np.ndarray,
    a: np.ndarray,
    slots: np.ndarray,
    log_ka: np.ndarray,
    tiles: np.ndarray,
    hi: int,
    pgram: np.ndarray,
    log_marg_all: np.ndarray,
    u_at_all: np.ndarray,
    axis_k: np.ndarray,
    only: int,
    ck: float,
    w0: float,
    pow2: np.ndarray,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    n = len(slots)
    ev, acts = np.empty(n), np.empty(n, np.intp)
    lm, ua = np.empty(n), np.empty(n)
    for i in range(n):
        s = slots[i]
        ev[i], acts[i], lm[i], ua[i] = e[s], a[s], log_marg_all[s], u_at_all[s]
    # The largest log weight per block, the non-empty blocks, each row's shift.
    m_b = np.full(_A, -math.inf)
    for i in range(n):
        m_b[acts[i]] = _max(m_b[acts[i]], ev[i])
    col = np.full(_A, -1, np.intp)
    blocks = np.empty(_A, np.intp)
    nb = 0
    top = -math.inf
    for b in range(_A):
        if m_b[b] > -math.inf:
            col[b], blocks[nb] = nb, b
            top = m_b[b] if nb == 0 else _max(top, m_b[b])
            nb += 1
    big = np.empty((_A, nb))
    m_all = np.empty(_A)
    for r in range(_A):
        acc = -math.inf
        for k in range(nb):
            x = log_ka[r, blocks[k]] + m_b[blocks[k]]
            big[r, k] = x
            acc = _max(acc, x)
        m_all[r] = acc
    rows_all = np.flatnonzero(m_all > -math.inf)
    by_axis = False
    if len(rows_all):
        low = m_all[rows_all[0]]
        for k in range(len(rows_all)):
            v = m_all[rows_all[k]]
            low = low if (low <= v or low != low) else v
        by_axis = top - low <= GRID_RANGE
    rows = rows_all if only < 0 else rows_all[rows_all == only]
    nr = len(rows)
    m_rows = np.empty(nr)
    for i in range(nr):
        m_rows[i] = m_all[rows[i]]
    cols = np.empty(n, np.intp)
    x = np.empty(n)
    for i in range(n):
        cols[i] = col[acts[i]]
        x[i] = ev[i] - m_b[acts[i]]
    w = np.empty(n)
    _exp_flat(x, w, pow2)
    xa = np.empty((nr, nb))
    for i in range(nr):
        for k in range(nb):
            xa[i, k] = big[rows[i], k] - m_rows[i]
    a_mat = np.empty((nr, nb))
    _exp_flat(xa.reshape(-1), a_mat.reshape(-1), pow2)
    # The counts: np.bincount's sums in sample order, then the rows' products.
    u_sum, u_sq = np.zeros(nb), np.zeros(nb)
    for i in range(n):
        u_sum[cols[i]] += w[i]
        u_sq[cols[i]] += w[i] * w[i]
    total, den = np.empty(nr), np.empty(nr)
    _matvec(a_mat, u_sum, total)
    _matvec(a_mat * a_mat, u_sq, den)
    log_total = np.empty(nr)
    _log_flat(total, log_total, pow2)
    log_count = m_rows + log_total
    ess = (total * total) / den
    # The prior's share and the factor from shifted to normalised weights.
    if w0 > 0:
        lw0 = _log1(w0, np.uint64(_bits(w0)), pow2)
        log_z = np.empty(nr)
        for i in range(nr):
            log_z[i] = _logaddexp1(log_count[i], lw0, pow2)
        pi0, scale = np.empty(nr), np.empty(nr)
        _exp_flat(lw0 - log_z, pi0, pow2)
        _exp_flat(m_rows - log_z, scale, pow2)
    else:
        pi0, scale = np.zeros(nr), 1.0 / total
    # The block sums over the tiles (tiled_block_sums), the prior points'.
    width = hi + (-hi % TILE)
    lab = np.full(width, _A, np.intp)
    wp = np.zeros(width)
    for i in range(n):
        lab[slots[i]], wp[slots[i]] = acts[i], w[i]
    sg = np.empty((_A + 1, width))
    _block_sums(tiles, lab, wp, sg)
    if n < hi:
        # The valid slots' columns (row _A, the left-out samples', is never read).
        sg_all = sg
        sg = np.empty((_A + 1, n))
        for b in range(_A):
            for i in range(n):
                sg[b, i] = sg_all[b, slots[i]]
    sgp = np.empty((nb, pgram.shape[1]))
    _row_sums(cols, slots, w, pgram, sgp)
    qp = _matmul_any(a_mat, sgp)
    for i in range(nr):
        qp[i] = scale[i] * qp[i]
    if by_axis:
        # fx.grid_product with the coefficients of estimator._grid_coefficients.
        s_b, t_a = np.zeros(_A), np.zeros(_A)
        fin = np.flatnonzero(m_b > -math.inf)
        xs = np.empty(len(fin))
        for k in range(len(fin)):
            xs[k] = m_b[fin[k]] - top
        ys = np.empty(len(fin))
        _exp_flat(xs, ys, pow2)
        for k in range(len(fin)):
            s_b[fin[k]] = ys[k]
        ta = np.empty(nr)
        _exp_flat(top - m_rows, ta, pow2)
        for i in range(nr):
            t_a[rows[i]] = ta[i]
        c3, c2, c1 = np.empty((_A, 5)), np.empty((_A, 5)), np.empty((_A, 5))
        for r in range(_A):
            for d in range(5):
                c3[r, d] = axis_k[r % 5, d] * s_b[r - r % 5 + d]
                c2[r, d] = axis_k[(r // 5) % 5, d]
                c1[r, d] = axis_k[r // 25, d] * t_a[r]
        q = np.empty(sg.shape)
        _grid_product(c3, c2, c1, sg, q)
        q_rows = rows
    else:
        # Shifts too far apart for one common scale: the 125 x B product.
        sgb = np.empty((nb, sg.shape[1]))
        for k in range(nb):
            sgb[k] = sg[blocks[k]]
        q = _matmul_any(a_mat, sgb)
        q_rows = np.arange(nr)
    sums = np.empty((2, nr))
    _rows(q, q_rows, scale, a_mat, cols, w, pi0, ua, lm, ck, sums)
    return rows, log_count, ess, pi0, qp, sums


def joint_pass(
    e: np.ndarray,
    a: np.ndarray,
    slots: np.ndarray,
    log_ka: np.ndarray,
    tiles: np.ndarray,
    hi: int,
    pgram: np.ndarray,
    log_marg: np.ndarray,
    u_at: np.ndarray,
    axis_k: np.ndarray,
    only: int | None,
    ck: float,
    prior_weight: float,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The joint estimator's rows, log count, ess, ``π_0``, prior products and row sums.

    Args:
        e: (≥ hi,) log context weight of every slot.
        a: (≥ hi,) action of every slot.
        slots: (n,) the valid slots, ascending.
        log_ka: (125, 125) log action kernel.
        tiles: The response Gram's tiles (:mod:`~cocreate_ma.agent.kernels.tiles`).
        hi: Slots in use (the Gram's side).
        pgram: (hi, M) prior-point Gram by slot.
        log_marg: (≥ hi,) leave-one-out log marginal of every slot.
        u_at: (≥ hi,) prior density at every slot's response.
        axis_k: (5, 5) the action kernel's factor per grid axis.
        only: One action's row alone, or None for all.
        ck: The response kernel's normaliser.
        prior_weight: The prior's weight ``w0``.

    Returns:
        ``(rows, log_count, ess, pi0, qp, s_q, s_m)``: the actions with a
        finite shift and, per row, its log count, ess, prior share, scaled
        prior-point products (R, M) and the sums ``Σ π log q``, ``Σ π log_marg``.
    """
    rows, log_count, ess, pi0, qp, sums = _pass(
        e,
        a,
        slots,
        log_ka,
        tiles,
        hi,
        pgram,
        log_marg,
        u_at,
        axis_k,
        -1 if only is None else int(only),
        float(ck),
        float(prior_weight),
        _POW2,
    )
    return rows, log_count, ess, pi0, qp, sums[0], sums[1]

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
def _max(a: float, b: float) -> float:
    # numpy's maximum: a NaN in either wins, and of two equal values the
    # second (max(-0.0, 0.0) is 0.0, max(0.0, -0.0) is -0.0).
    return a if (a > b or a != a) else b


@inline
def _log_gauss(x: np.ndarray, x_sq: float, y: np.ndarray, y_sq: float) -> float:
    # -|x - y|² / 2 from the norms, as the store's kernels: |x|² - 2 x·y + |y|²,
    # the dot product summed in order, clipped at 0 (rounding may go below).
    dot = 0.0
    for p in range(len(y)):
        dot += x[p] * y[p]
    return _max(x_sq - 2.0 * dot + y_sq, 0.0) * -0.5


@jit
def _matmul_any(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    # fx.matmul: either kernel gives the same bits; the faster by b's width.
    out = np.empty((a.shape[0], b.shape[1]))
    if b.shape[1] < _NARROW:
        _matmul_narrow(a, b, out)
    else:
        _matmul(a, b, out)
    return out


@inline
def _pairwise_block(a: np.ndarray, lo: int, n: int) -> float:
    # numpy's pairwise sum of a[lo : lo + n] for n <= 128: eight partial sums.
    if n < 8:
        res = 0.0
        for i in range(n):
            res += a[lo + i]
        return res
    r0, r1, r2, r3 = a[lo], a[lo + 1], a[lo + 2], a[lo + 3]
    r4, r5, r6, r7 = a[lo + 4], a[lo + 5], a[lo + 6], a[lo + 7]
    i = 8
    while i < n - n % 8:
        r0, r1 = r0 + a[lo + i], r1 + a[lo + i + 1]
        r2, r3 = r2 + a[lo + i + 2], r3 + a[lo + i + 3]
        r4, r5 = r4 + a[lo + i + 4], r5 + a[lo + i + 5]
        r6, r7 = r6 + a[lo + i + 6], r7 + a[lo + i + 7]
        i += 8
    res = ((r0 + r1) + (r2 + r3)) + ((r4 + r5) + (r6 + r7))
    while i < n:
        res += a[lo + i]
        i += 1
    return float(res)


@jit
def _pairwise_sum(a: np.ndarray, n: int) -> float:
    # numpy's pairwise sum of a[:n] (what np.add.reduce runs along a contiguous
    # axis): blocks of at most 128, above that the two halves (the first a
    # multiple of 8) summed apart and added. The halves' tree is walked with
    # a stack (a recursive function does not load from numba's cache).
    if n <= 128:
        return _pairwise_block(a, 0, n)
    los, ns = np.empty(128, np.intp), np.empty(128, np.intp)
    opened = np.zeros(128, np.bool_)
    vals = np.empty(128)
    top, nv = 0, 0
    los[0], ns[0] = 0, n
    while top >= 0:
        lo, m = los[top], ns[top]
        if m <= 128:
            vals[nv] = _pairwise_block(a, lo, m)
            nv += 1
            top -= 1
        elif opened[top]:
            vals[nv - 2] = vals[nv - 2] + vals[nv - 1]
            nv -= 1
            top -= 1
        else:
            opened[top] = True
            m2 = m // 2
            m2 -= m2 % 8
            # The second half below the first on the stack: the first is summed first.
            los[top + 1], ns[top + 1], opened[top + 1] = lo + m2, m - m2, False
            los[top + 2], ns[top + 2], opened[top + 2] = lo, m2, False
            top += 2
    return float(vals[0])


@jit
def _pass(
    z: np.ndarray,
    zz: float,
    zc: np.ndarray,
    zc_sq: np.ndarray,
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
    consts: np.ndarray,
    out: np.ndarray,
    pow2: np.ndarray,
) -> None:
    ck, w0, u_box, mean_log_pmarg, h_k = consts[0], consts[1], consts[2], consts[3], consts[4]
    n = len(slots)
    ev, acts = np.empty(n), np.empty(n, np.intp)
    lm, ua = np.empty(n), np.empty(n)
    for i in range(n):
        s = slots[i]
        ev[i] = _log_gauss(zc[s], zc_sq[s], z, zz)  # store._context_log_weights
        acts[i], lm[i], ua[i] = a[s], log_marg_all[s], u_at_all[s]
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
            low = low if (low < v or low != low) else v  # numpy's minimum, as _max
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
    # The prior's part (estimator.with_prior) and the rows into out's columns.
    info = sums[0] - sums[1]
    entropy = -sums[0]
    if w0 > 0:
        m = qp.shape[1]
        for i in range(nr):
            qp[i] = qp[i] * ck + pi0[i] * u_box
        log_qp = np.empty((nr, m))
        _log_flat(qp.reshape(-1), log_qp.reshape(-1), pow2)
        mean_log_qp = np.empty(nr)
        for i in range(nr):
            mean_log_qp[i] = (0.0 + _pairwise_sum(log_qp[i], m)) / m
        info += pi0 * (mean_log_qp - mean_log_pmarg)
        entropy -= pi0 * mean_log_qp
    neg_log_u = -_log1(u_box, np.uint64(_bits(u_box)), pow2)
    for i in range(nr):
        r = rows[i]
        out[0, r] = info[i]
        out[1, r] = _max(entropy[i], h_k + pi0[i] * (neg_log_u - h_k))
        out[2, r] = ess[i]
        out[3, r] = log_count[i]


def joint_pass(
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
    only: int | None,
    consts: tuple[float, float, float, float, float],
    empty: tuple[float, float],
) -> np.ndarray:
    """The joint estimator's I, H, ess and log count of every action at one context.

    Args:
        z: (d_c,) the context, whitened.
        zc: (≥ hi, d_c) the samples' whitened contexts by slot.
        zc_sq: (≥ hi,) their squared norms.
        slots: (n,) the valid slots, ascending.
        a: (≥ hi,) action of every slot.
        log_ka: (125, 125) log action kernel.
        tiles: The response Gram's tiles (:mod:`~cocreate_ma.agent.kernels.tiles`).
        hi: Slots in use (the Gram's side).
        pgram: (hi, M) prior-point Gram by slot.
        log_marg: (≥ hi,) leave-one-out log marginal of every slot.
        u_at: (≥ hi,) prior density at every slot's response.
        axis_k: (5, 5) the action kernel's factor per grid axis.
        only: One action's row alone, or None for all.
        consts: The response kernel's normaliser, the prior's weight ``w0``,
            the prior's density over its box, the mean log marginal at the
            prior points and one kernel's entropy.
        empty: ``(I, H)`` of an action without samples (the prior alone).

    Returns:
        (4, 125): I, H, ess and log count; an action without a finite shift
        (or not ``only``) keeps ``empty``'s values, ess 0 and log count ``-inf``.
    """
    out = np.empty((4, 125))
    out[0], out[1], out[2], out[3] = empty[0], empty[1], 0.0, -math.inf
    _pass(
        z,
        float((z * z).sum()),
        zc,
        zc_sq,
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
        np.asarray(consts, dtype=np.float64),
        out,
        _POW2,
    )
    return out

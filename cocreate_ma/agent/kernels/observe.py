"""The joint memory's score of one observation and its caches of a new sample, compiled.

:func:`joint_log_conditional` computes what
:meth:`~cocreate_ma.agent.memory.pooled.PooledMemory.log_conditional` computes,
with the joint action kernel's weights, step for step: the context log weights, the
action kernel's log weights, the response kernel at ``r``, the log count
(``np.sum``'s pairwise sum, as in :mod:`~cocreate_ma.agent.kernels.joint`)
and the log-sum-exps (``fx.logsumexp``'s loop). One call instead of some
twenty numpy calls per observation. :func:`joint_add_caches` is what
:meth:`~cocreate_ma.agent.memory.store.KernelMemory.add` and the joint
memory's ``_added`` compute of a new sample: its response kernel against
every slot for the marginal's sums, its prior-point row and its Gram row and
column in the tiles, the same operations in the same order.
"""

from __future__ import annotations

import math

import numpy as np

from cocreate_ma.agent.kernels.elementwise import (
    _POW2,
    _bits,
    _exp_flat,
    _log1,
    _logaddexp1,
    _logsumexp_rows,
)
from cocreate_ma.agent.kernels.jit import jit
from cocreate_ma.agent.kernels.joint import _log_gauss, _max, _pairwise_sum
from cocreate_ma.agent.kernels.tiles import _set_lines

__all__ = ["joint_add_caches", "joint_log_conditional"]


@jit
def _log_conditional(
    z: np.ndarray,
    zz: float,
    zc: np.ndarray,
    zc_sq: np.ndarray,
    valid: np.ndarray,
    ka_row: np.ndarray,
    a: np.ndarray,
    zr: np.ndarray,
    zr_all: np.ndarray,
    log_ck: float,
    u: float,
    w0: float,
    pow2: np.ndarray,
) -> float:
    hi = len(valid)
    dr = len(zr)
    lw = np.empty(hi)
    log_kr = np.empty(hi)
    m = -math.inf
    for i in range(hi):
        e = _log_gauss(zc[i], zc_sq[i], z, zz) if valid[i] else -math.inf
        lw[i] = ka_row[a[i]] + e
        m = lw[i] if i == 0 else _max(m, lw[i])
        sq = 0.0
        for p in range(dr):
            d = zr_all[i, p] - zr[p]
            sq = sq + d * d
        log_kr[i] = log_ck - 0.5 * sq
    if not (m > -math.inf and m < math.inf):
        if u > 0:
            return float(_log1(u, np.uint64(_bits(u)), pow2))
        return -math.inf
    shifted = np.empty(hi)
    _exp_flat(lw - m, shifted, pow2)
    total = 0.0 + _pairwise_sum(shifted, hi)
    log_count = m + _log1(total, np.uint64(_bits(total)), pow2)
    one = np.empty(1)
    _logsumexp_rows((lw + log_kr).reshape(1, hi), one, pow2)
    terms = np.empty((1, 2 if u > 0 else 1))
    terms[0, 0] = one[0]
    if u > 0:
        x = w0 * u
        terms[0, 1] = _log1(x, np.uint64(_bits(x)), pow2)
    lw0 = _log1(w0, np.uint64(_bits(w0)), pow2)
    log_z = _logaddexp1(log_count, lw0, pow2)
    _logsumexp_rows(terms, one, pow2)
    return float(one[0] - log_z)


def joint_log_conditional(
    z: np.ndarray,
    zc: np.ndarray,
    zc_sq: np.ndarray,
    valid: np.ndarray,
    ka_row: np.ndarray,
    a: np.ndarray,
    zr: np.ndarray,
    zr_all: np.ndarray,
    log_ck: float,
    u: float,
    w0: float,
) -> float:
    """``log p(r|c, a)`` of the joint memory.

    Args:
        z: (d_c,) the context, whitened.
        zc: (≥ hi, d_c) the samples' whitened contexts by slot.
        zc_sq: (≥ hi,) their squared norms.
        valid: (hi,) which slots hold a sample.
        ka_row: (125,) the log action kernel's row of the action.
        a: (≥ hi,) action of every slot.
        zr: (d_r,) the response, whitened.
        zr_all: (≥ hi, d_r) the samples' whitened responses by slot.
        log_ck: Log of the response kernel's normaliser.
        u: The prior's density at the response.
        w0: The prior's weight.
    """
    return float(
        _log_conditional(
            z,
            float((z * z).sum()),
            zc,
            zc_sq,
            valid,
            ka_row,
            a,
            zr,
            zr_all,
            float(log_ck),
            float(u),
            float(w0),
            _POW2,
        )
    )


@jit
def _add_caches(
    slot: int,
    zr: np.ndarray,
    zr_sq: np.ndarray,
    valid: np.ndarray,
    zp: np.ndarray,
    gsum: np.ndarray,
    pgsum: np.ndarray,
    tiles: np.ndarray,
    pgram: np.ndarray,
    pow2: np.ndarray,
) -> None:
    hi = len(valid)
    dr = zr.shape[1]
    # store._response_gram's row of the new sample, for the marginal's sums.
    arg = np.empty(hi)
    for i in range(hi):
        arg[i] = _log_gauss(zr[i], zr_sq[i], zr[slot], zr_sq[slot])
    g = np.empty(hi)
    _exp_flat(arg, g, pow2)
    for i in range(hi):
        if not valid[i]:
            g[i] = 0.0
    g[slot] = 0.0
    for i in range(hi):
        gsum[i] = gsum[i] + g[i]
    gsum[slot] = 1.0 + (0.0 + _pairwise_sum(g, hi))
    # blocks.gram_rows: the explicit differences, for the prior points and the tiles.
    m = zp.shape[0]
    parg = np.empty(m)
    for k in range(m):
        sq = 0.0
        for p in range(dr):
            d = zr[slot, p] - zp[k, p]
            sq = sq + d * d
        parg[k] = -0.5 * sq
    gp = np.empty(m)
    _exp_flat(parg, gp, pow2)
    for k in range(m):
        pgsum[k] = pgsum[k] + gp[k]
    for i in range(hi):
        sq = 0.0
        for p in range(dr):
            d = zr[slot, p] - zr[i, p]
            sq = sq + d * d
        arg[i] = -0.5 * sq
    row = np.empty((1, hi))
    _exp_flat(arg, row[0], pow2)
    for i in range(hi):
        if not valid[i]:
            row[0, i] = 0.0
    idx = np.empty(1, np.intp)
    idx[0] = slot
    _set_lines(tiles, idx, row)
    pgram[slot] = gp


def joint_add_caches(
    slot: int,
    zr: np.ndarray,
    zr_sq: np.ndarray,
    valid: np.ndarray,
    zp: np.ndarray,
    gsum: np.ndarray,
    pgsum: np.ndarray,
    tiles: np.ndarray,
    pgram: np.ndarray,
) -> None:
    """Update the caches of the joint memory for the sample just put in ``slot``.

    Args:
        slot: The new sample's slot.
        zr: (≥ hi, d_r) whitened responses by slot.
        zr_sq: (≥ hi,) their squared norms.
        valid: (hi,) which slots hold a sample (``slot`` among them).
        zp: (M, d_r) the prior points, whitened.
        gsum: (≥ hi,) each slot's response Gram row sum; ``slot``'s kernel is
            added to every slot's and ``slot``'s own set (1 for itself).
        pgsum: (M,) each prior point's Gram sum, ``slot``'s kernel added.
        tiles: The response Gram's tiles; ``slot``'s row and column set.
        pgram: (≥ hi, M) the prior-point Gram by slot; ``slot``'s row set.
    """
    _add_caches(slot, zr, zr_sq, valid, zp, gsum, pgsum, tiles, pgram, _POW2)

"""The joint estimator's per-row sums in one compiled pass, with the same bits on every CPU.

For every row ``r`` (an action) and entry ``i`` (a sample) the joint memory's
indices need the weight ``π_ri``, the leave-one-out conditional density
``q_ri`` at the entry's response, ``log q_ri``, and two sums over the row.
:func:`loo_row_sums` computes them element by element, without an (R, n)
temporary per step: the operations of every element are the ones written
out in ``_fill`` (each rounded as IEEE 754 requires), and each row's sums run
over ``i`` in ascending order, so the result does not depend on the vector
width, the CPU or how many rows are computed in one call.
"""

from __future__ import annotations

import numpy as np

from cocreate_ma.agent.kernels.elementwise import _POW2, _bits, _float, _log1, _log_core
from cocreate_ma.agent.kernels.jit import inline, jit

__all__ = ["loo_row_sums"]

_TINY = 1e-300
_MANT = 0x000FFFFFFFFFFFFF
_SQRT2_MANT = 0x6A09E667F3BCD
_ONE_BITS = 0x3FF0000000000000
_TWO52_BITS = 0x4330000000000000
_TWO52 = 4503599627370496.0


@inline
def _log_normal(x: float) -> float:
    # fdlibm's log for a positive normal x without branches (as _log_flat).
    b = _bits(x)
    mant = b & _MANT
    up = int(mant > _SQRT2_MANT)
    f = _float(mant | (_ONE_BITS - (up << 52))) - 1.0
    k = _float(((b >> 52) & 0x7FF) + up + _TWO52_BITS) - (_TWO52 + 1023.0)
    return _log_core(f, k)


@jit
def _fill(
    r: int,
    qr: np.ndarray,
    scale: np.ndarray,
    a_mat: np.ndarray,
    cols: np.ndarray,
    w: np.ndarray,
    pi0: np.ndarray,
    u_at: np.ndarray,
    ck: float,
    pi_buf: np.ndarray,
    lq_buf: np.ndarray,
) -> None:
    # Row r's π and log q into the buffers; short loops of one kind each, so
    # that each vectorises.
    sr, p0r = scale[r], pi0[r]
    ar = a_mat[r]
    n = len(w)
    for i in range(n):
        pi_buf[i] = (sr * ar[cols[i]]) * w[i]
    for i in range(n):
        pi = pi_buf[i]
        v = ((sr * qr[i]) * ck + p0r * u_at[i] - ck * pi) / max(1.0 - pi, _TINY)
        lq_buf[i] = max(v, _TINY)
    special = 0
    for i in range(n):
        special += int(((_bits(lq_buf[i]) >> 52) & 0xFFF) >= 0x7FF)
    if special:
        # inf or NaN (max() already lifted zeros and negatives): the scalar
        # form for those, as fx.log does.
        for i in range(n):
            v = lq_buf[i]
            b = _bits(v)
            lq_buf[i] = (
                _log1(v, np.uint64(b), _POW2) if ((b >> 52) & 0xFFF) >= 0x7FF else _log_normal(v)
            )
    else:
        for i in range(n):
            lq_buf[i] = _log_normal(lq_buf[i])


@jit
def _rows(
    q: np.ndarray,
    q_rows: np.ndarray,
    scale: np.ndarray,
    a_mat: np.ndarray,
    cols: np.ndarray,
    w: np.ndarray,
    pi0: np.ndarray,
    u_at: np.ndarray,
    log_marg: np.ndarray,
    ck: float,
    out: np.ndarray,
) -> None:
    n = len(w)
    n_rows = len(q_rows)
    pi_buf = np.empty((4, n))
    lq_buf = np.empty((4, n))
    # Four rows at a time: eight ordered sums in flight instead of two.
    for r0 in range(0, n_rows - n_rows % 4, 4):
        for k in range(4):
            r = r0 + k
            _fill(r, q[q_rows[r]], scale, a_mat, cols, w, pi0, u_at, ck, pi_buf[k], lq_buf[k])
        p0, p1, p2, p3 = pi_buf[0], pi_buf[1], pi_buf[2], pi_buf[3]
        l0, l1, l2, l3 = lq_buf[0], lq_buf[1], lq_buf[2], lq_buf[3]
        q0 = q1 = q2 = q3 = 0.0
        m0 = m1 = m2 = m3 = 0.0
        for i in range(n):
            lm = log_marg[i]
            q0 += p0[i] * l0[i]
            q1 += p1[i] * l1[i]
            q2 += p2[i] * l2[i]
            q3 += p3[i] * l3[i]
            m0 += p0[i] * lm
            m1 += p1[i] * lm
            m2 += p2[i] * lm
            m3 += p3[i] * lm
        out[0, r0], out[0, r0 + 1], out[0, r0 + 2], out[0, r0 + 3] = q0, q1, q2, q3
        out[1, r0], out[1, r0 + 1], out[1, r0 + 2], out[1, r0 + 3] = m0, m1, m2, m3
    for r in range(n_rows - n_rows % 4, n_rows):
        _fill(r, q[q_rows[r]], scale, a_mat, cols, w, pi0, u_at, ck, pi_buf[0], lq_buf[0])
        s_q = 0.0
        s_m = 0.0
        for i in range(n):
            s_q += pi_buf[0, i] * lq_buf[0, i]
            s_m += pi_buf[0, i] * log_marg[i]
        out[0, r], out[1, r] = s_q, s_m


def loo_row_sums(
    q: np.ndarray,
    scale: np.ndarray,
    a_mat: np.ndarray,
    cols: np.ndarray,
    w: np.ndarray,
    pi0: np.ndarray,
    u_at: np.ndarray,
    log_marg: np.ndarray,
    ck: float,
    q_rows: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """``(Σ_i π_ri log q_ri, Σ_i π_ri log_marg_i)`` per row ``r``, each summed over ``i`` in order.

    With ``π_ri = (scale_r · a_mat[r, cols_i]) · w_i``, ``q_ri`` is the
    leave-one-out density ``((scale_r · q[r, i]) · ck + pi0_r · u_at_i - ck · π_ri)
    / max(1 - π_ri, 1e-300)``, floored at 1e-300 (a zero weight meets a zero
    density only where the product must be 0).

    Args:
        q: (≥ R, n) unnormalised Gram products ``Σ_b a_mat[r, b] SG[b, i]``.
        scale: (R,) each row's factor from shifted to normalised weights.
        a_mat: (R, B) the rows' shifted action-kernel weights per block.
        cols: (n,) block of every entry.
        w: (n,) each entry's shifted context weight.
        pi0: (R,) the prior's share per row.
        u_at: (n,) the prior density at each entry's response.
        log_marg: (n,) the leave-one-out log marginal at each entry's response.
        ck: The response kernel's normaliser.
        q_rows: (R,) the row of ``q`` of each row (default: row ``r`` is ``q[r]``).
    """
    if q_rows is None:
        q_rows = np.arange(q.shape[0])
    out = np.empty((2, len(q_rows)))
    _rows(
        np.ascontiguousarray(q, dtype=np.float64),
        np.ascontiguousarray(q_rows, dtype=np.intp),
        np.ascontiguousarray(scale, dtype=np.float64),
        np.ascontiguousarray(a_mat, dtype=np.float64),
        np.ascontiguousarray(cols, dtype=np.intp),
        np.ascontiguousarray(w, dtype=np.float64),
        np.ascontiguousarray(pi0, dtype=np.float64),
        np.ascontiguousarray(u_at, dtype=np.float64),
        np.ascontiguousarray(log_marg, dtype=np.float64),
        float(ck),
        out,
    )
    return out[0], out[1]

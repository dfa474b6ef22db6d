"""Matrix products with a fixed order of summation, in place of BLAS.

Every output is a sum over the inner index in ascending order, whatever the
CPU: BLAS would pick its kernel, and with it the order of the sums, by CPU.
The loops are written so that numba vectorises them along independent
outputs (never across one sum), which keeps them near BLAS's speed: see
:func:`matmul`.
"""

from __future__ import annotations

import numpy as np

from cocreate_ma.agent.kernels.jit import jit

__all__ = [
    "batched_matvec",
    "matmul",
    "matvec",
    "packed_symv",
    "symv",
    "weighted_row_sums",
]

#: Columns of b per pass of :func:`matmul` (b's rows of one pass stay in cache).
_TILE = 256


@jit
def _matmul(a: np.ndarray, b: np.ndarray, out: np.ndarray) -> None:
    # out[i, j] = (((0 + a[i, 0] b[0, j]) + a[i, 1] b[1, j]) + ...), in this
    # order for every element. Eight terms are added per load and store of
    # out[i, j] (the same additions in the same order), two rows share each
    # load of b, and the inner loop runs along j, so it vectorises.
    m, k = a.shape
    n = b.shape[1]
    k8 = k - k % 8
    m2 = m - m % 2
    for j0 in range(0, n, _TILE):
        j1 = min(j0 + _TILE, n)
        w = j1 - j0
        for i in range(0, m2, 2):
            o = out[i, j0:j1]
            u = out[i + 1, j0:j1]
            for j in range(w):
                o[j] = 0.0
                u[j] = 0.0
            for p in range(0, k8, 8):
                c0, c1, c2, c3 = a[i, p], a[i, p + 1], a[i, p + 2], a[i, p + 3]
                c4, c5, c6, c7 = a[i, p + 4], a[i, p + 5], a[i, p + 6], a[i, p + 7]
                d0, d1, d2, d3 = a[i + 1, p], a[i + 1, p + 1], a[i + 1, p + 2], a[i + 1, p + 3]
                d4, d5, d6, d7 = a[i + 1, p + 4], a[i + 1, p + 5], a[i + 1, p + 6], a[i + 1, p + 7]
                b0, b1, b2, b3 = b[p, j0:j1], b[p + 1, j0:j1], b[p + 2, j0:j1], b[p + 3, j0:j1]
                b4, b5, b6, b7 = b[p + 4, j0:j1], b[p + 5, j0:j1], b[p + 6, j0:j1], b[p + 7, j0:j1]
                for j in range(w):
                    x0, x1, x2, x3 = b0[j], b1[j], b2[j], b3[j]
                    x4, x5, x6, x7 = b4[j], b5[j], b6[j], b7[j]
                    v = o[j] + c0 * x0
                    v = v + c1 * x1
                    v = v + c2 * x2
                    v = v + c3 * x3
                    v = v + c4 * x4
                    v = v + c5 * x5
                    v = v + c6 * x6
                    o[j] = v + c7 * x7
                    v = u[j] + d0 * x0
                    v = v + d1 * x1
                    v = v + d2 * x2
                    v = v + d3 * x3
                    v = v + d4 * x4
                    v = v + d5 * x5
                    v = v + d6 * x6
                    u[j] = v + d7 * x7
            for p in range(k8, k):
                c, d, bp = a[i, p], a[i + 1, p], b[p, j0:j1]
                for j in range(w):
                    o[j] = o[j] + c * bp[j]
                    u[j] = u[j] + d * bp[j]
        for i in range(m2, m):
            o = out[i, j0:j1]
            for j in range(w):
                o[j] = 0.0
            for p in range(k):
                c, bp = a[i, p], b[p, j0:j1]
                for j in range(w):
                    o[j] = o[j] + c * bp[j]


#: Below this many columns of b, :func:`matmul` runs along a's columns instead.
_NARROW = 64


@jit
def _matmul_narrow(a: np.ndarray, b: np.ndarray, out: np.ndarray) -> None:
    # The same sums as _matmul, in the same order, for a b of few columns
    # (the prior points): vectorised along the rows of a (a's transpose read
    # row by row), four columns of b per pass, where _matmul's rows of b are
    # too short to fill the vectors.
    m, k = a.shape
    n = b.shape[1]
    at = np.empty((k, m))
    for i in range(m):
        for p in range(k):
            at[p, i] = a[i, p]
    acc = np.empty((4, m))
    s0, s1, s2, s3 = acc[0], acc[1], acc[2], acc[3]
    n4 = n - n % 4
    for j in range(0, n4, 4):
        for i in range(m):
            s0[i] = 0.0
            s1[i] = 0.0
            s2[i] = 0.0
            s3[i] = 0.0
        for p in range(k):
            ap = at[p]
            b0, b1, b2, b3 = b[p, j], b[p, j + 1], b[p, j + 2], b[p, j + 3]
            for i in range(m):
                x = ap[i]
                s0[i] = s0[i] + x * b0
                s1[i] = s1[i] + x * b1
                s2[i] = s2[i] + x * b2
                s3[i] = s3[i] + x * b3
        for i in range(m):
            out[i, j], out[i, j + 1], out[i, j + 2], out[i, j + 3] = s0[i], s1[i], s2[i], s3[i]
    for j in range(n4, n):
        for i in range(m):
            s0[i] = 0.0
        for p in range(k):
            ap = at[p]
            bj = b[p, j]
            for i in range(m):
                s0[i] = s0[i] + ap[i] * bj
        for i in range(m):
            out[i, j] = s0[i]


@jit
def _row_sums(
    rows: np.ndarray, src: np.ndarray, w: np.ndarray, g: np.ndarray, out: np.ndarray
) -> None:
    out[:, :] = 0.0
    for e in range(len(w)):
        o = out[rows[e]]
        gr = g[src[e]]
        c = w[e]
        for i in range(g.shape[1]):
            o[i] = o[i] + c * gr[i]


def weighted_row_sums(
    rows: np.ndarray, src: np.ndarray, w: np.ndarray, g: np.ndarray, n_rows: int
) -> np.ndarray:
    """``out[r] = Σ_e [rows[e] = r] w[e] g[src[e]]``, the entries ``e`` in ascending order.

    The sparse-times-dense product ``W @ g`` for ``W[rows[e], src[e]] = w[e]``,
    reading each used row of ``g`` once.

    Args:
        rows: (E,) output row of each entry.
        src: (E,) row of ``g`` of each entry.
        w: (E,) weights.
        g: (S, n) rows to sum.
        n_rows: Number of output rows.
    """
    out = np.empty((n_rows, g.shape[1]))
    _row_sums(rows, src, np.ascontiguousarray(w, dtype=np.float64), g, out)
    return out


@jit
def _matvec(a: np.ndarray, x: np.ndarray, out: np.ndarray) -> None:
    # Four rows at a time: four independent sums in flight, each still in order.
    m, k = a.shape
    m4 = m - m % 4
    for i in range(0, m4, 4):
        s0 = s1 = s2 = s3 = 0.0
        for p in range(k):
            xp = x[p]
            s0 += a[i, p] * xp
            s1 += a[i + 1, p] * xp
            s2 += a[i + 2, p] * xp
            s3 += a[i + 3, p] * xp
        out[i], out[i + 1], out[i + 2], out[i + 3] = s0, s1, s2, s3
    for i in range(m4, m):
        s = 0.0
        for p in range(k):
            s += a[i, p] * x[p]
        out[i] = s


def matmul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``a @ b`` for 2-D ``a`` and 1-D or 2-D ``b``, summed over the inner index in order.

    A ``b`` of fewer than 64 columns is taken a column at a time along the
    rows of ``a`` (the same sums in the same order, so the same bits).
    """
    a = np.asarray(a, dtype=np.float64)
    b = np.asarray(b, dtype=np.float64)
    if b.ndim == 1:
        return matvec(a, b)
    if a.shape[1] != b.shape[0]:
        raise ValueError(f"matmul: shapes {a.shape} and {b.shape} do not align")
    out = np.empty((a.shape[0], b.shape[1]))
    kernel = _matmul_narrow if b.shape[1] < _NARROW else _matmul
    kernel(np.ascontiguousarray(a), np.ascontiguousarray(b), out)
    return out


@jit
def _batched_matvec(a: np.ndarray, x: np.ndarray, out: np.ndarray) -> None:
    for b in range(a.shape[0]):
        for i in range(a.shape[1]):
            s = 0.0
            for p in range(a.shape[2]):
                s += a[b, i, p] * x[b, p, 0]
            out[b, i] = s


def batched_matvec(a: np.ndarray, x: np.ndarray) -> np.ndarray:
    """``(a @ x)[:, :, 0]`` for a stack ``a`` (B, m, k) and ``x`` (B, k, 1), in order."""
    if a.shape[0] != x.shape[0] or a.shape[2] != x.shape[1]:
        raise ValueError(f"batched_matvec: shapes {a.shape} and {x.shape} do not align")
    out = np.empty(a.shape[:2])
    _batched_matvec(a, x, out)
    return out


@jit
def _vecmat(x: np.ndarray, g: np.ndarray, out: np.ndarray) -> None:
    # out[j] = (((0 + x[0] g[0, j]) + x[1] g[1, j]) + ...), eight rows per
    # load and store of out[j], as in _matmul.
    k, n = g.shape
    k8 = k - k % 8
    for j in range(n):
        out[j] = 0.0
    for p in range(0, k8, 8):
        c0, c1, c2, c3 = x[p], x[p + 1], x[p + 2], x[p + 3]
        c4, c5, c6, c7 = x[p + 4], x[p + 5], x[p + 6], x[p + 7]
        g0, g1, g2, g3 = g[p], g[p + 1], g[p + 2], g[p + 3]
        g4, g5, g6, g7 = g[p + 4], g[p + 5], g[p + 6], g[p + 7]
        for j in range(n):
            v = out[j] + c0 * g0[j]
            v = v + c1 * g1[j]
            v = v + c2 * g2[j]
            v = v + c3 * g3[j]
            v = v + c4 * g4[j]
            v = v + c5 * g5[j]
            v = v + c6 * g6[j]
            out[j] = v + c7 * g7[j]
    for p in range(k8, k):
        c, gp = x[p], g[p]
        for j in range(n):
            out[j] = out[j] + c * gp[j]


def symv(g: np.ndarray, x: np.ndarray) -> np.ndarray:
    """``g @ x`` for a symmetric ``g``, computed as ``x @ g``: ``Σ_p x[p] g[p, j]`` in order.

    Reads ``g`` row by row and vectorises along them, so it runs at the speed
    of reading ``g`` once; :func:`matvec`'s sums run along rows instead.
    """
    g = np.asarray(g, dtype=np.float64)
    if g.ndim != 2 or g.shape[0] != g.shape[1] or g.shape[0] != len(x):
        raise ValueError(f"symv: shapes {g.shape} and {np.shape(x)} do not align")
    out = np.empty(g.shape[1])
    _vecmat(np.ascontiguousarray(x, dtype=np.float64), g, out)
    return out


def matvec(a: np.ndarray, x: np.ndarray) -> np.ndarray:
    """``a @ x`` for 2-D ``a`` and 1-D ``x``: each row's sum over its columns in order."""
    a = np.asarray(a, dtype=np.float64)
    x = np.asarray(x, dtype=np.float64)
    if a.shape[1] != x.shape[0]:
        raise ValueError(f"matvec: shapes {a.shape} and {x.shape} do not align")
    out = np.empty(a.shape[0])
    _matvec(a, np.ascontiguousarray(x), out)
    return out


@jit
def _packed_symv(n: int, gp: np.ndarray, x: np.ndarray, out: np.ndarray) -> None:
    for i in range(n):
        out[i] = 0.0
    for i in range(n):
        row = i * (i + 1) // 2
        s = 0.0
        xi = x[i]
        for j in range(i):
            g = gp[row + j]
            s += g * x[j]
            out[j] += g * xi
        out[i] += s + gp[row + i] * xi


def packed_symv(n: int, gp: np.ndarray, x: np.ndarray) -> np.ndarray:
    """``G @ x`` for the symmetric (n, n) ``G`` stored as its lower triangle row by row."""
    out = np.empty(n)
    _packed_symv(n, gp, np.ascontiguousarray(x, dtype=np.float64), out)
    return out

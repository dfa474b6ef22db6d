"""A product with a kernel that factorises over the 5 x 5 x 5 action grid, in a fixed order.

An action kernel that is a product of one kernel per posture axis,
``K[a, b] = K1[a1, b1] K2[a2, b2] K3[a3, b3]`` (action ``a = 25 a1 + 5 a2 + a3``),
applied to 125 rows costs three passes of five terms each instead of one of
125: :func:`grid_product`. Each pass sums its five terms in ascending order,
vectorised along the columns (independent outputs), so the result is the
same on every CPU.
"""

from __future__ import annotations

import numpy as np

from cocreate_ma.agent.kernels.jit import jit

__all__ = ["grid_product"]

#: Columns per tile: a tile's three 125-row buffers stay in a core's cache.
_TILE = 256


@jit
def _pass(
    coef: np.ndarray,
    src: np.ndarray,
    s0: int,
    dst: np.ndarray,
    d0: int,
    stride: int,
    w: int,
) -> None:
    # dst[r, d0 + j] = ((((c[r, 0] src[s_0, s0 + j] + c[r, 1] src[s_1, s0 + j]) + ...)
    # with s_k the row of r with its digit of this axis set to k.
    for r in range(125):
        digit = (r // stride) % 5
        base = r - digit * stride
        c0, c1, c2, c3, c4 = coef[r, 0], coef[r, 1], coef[r, 2], coef[r, 3], coef[r, 4]
        x0 = src[base, s0 : s0 + w]
        x1 = src[base + stride, s0 : s0 + w]
        x2 = src[base + 2 * stride, s0 : s0 + w]
        x3 = src[base + 3 * stride, s0 : s0 + w]
        x4 = src[base + 4 * stride, s0 : s0 + w]
        o = dst[r, d0 : d0 + w]
        for j in range(w):
            v = c0 * x0[j]
            v = v + c1 * x1[j]
            v = v + c2 * x2[j]
            v = v + c3 * x3[j]
            o[j] = v + c4 * x4[j]


@jit
def _grid_product(
    c3: np.ndarray, c2: np.ndarray, c1: np.ndarray, x: np.ndarray, out: np.ndarray
) -> None:
    # Tile by tile: the first pass reads x, the last writes out, the two
    # buffers between them stay in cache.
    n = x.shape[1]
    mid = np.empty((125, _TILE))
    last = np.empty((125, _TILE))
    for j0 in range(0, n, _TILE):
        w = min(j0 + _TILE, n) - j0
        _pass(c3, x, j0, mid, 0, 1, w)
        _pass(c2, mid, 0, last, 0, 5, w)
        _pass(c1, last, 0, out, j0, 25, w)


def grid_product(c3: np.ndarray, c2: np.ndarray, c1: np.ndarray, x: np.ndarray) -> np.ndarray:
    """``out[a] = Σ_b1 c1[a, b1] Σ_b2 c2[·, b2] Σ_b3 c3[·, b3] x[b]``, axis by axis.

    The grasp axis (``a3``, stride 1) first, then height (stride 5), then
    reach (stride 25): pass ``k`` maps rows ``r`` to
    ``Σ_d coef_k[r, d] src[r with its axis-k digit set to d]``, the five
    terms in ascending ``d``. Each ``coef_k`` is (125, 5), one row per output
    row, so that per-row and per-input-row factors can be folded in.

    Args:
        c3: (125, 5) coefficients of the first pass (grasp axis).
        c2: (125, 5) coefficients of the second pass (height axis).
        c1: (125, 5) coefficients of the last pass (reach axis).
        x: (125, n) rows indexed by action.
    """
    x = np.ascontiguousarray(x, dtype=np.float64)
    if x.shape[0] != 125:
        raise ValueError(f"grid_product: x needs 125 rows, got {x.shape}")
    out = np.empty(x.shape)
    _grid_product(
        np.ascontiguousarray(c3, dtype=np.float64),
        np.ascontiguousarray(c2, dtype=np.float64),
        np.ascontiguousarray(c1, dtype=np.float64),
        x,
        out,
    )
    return out

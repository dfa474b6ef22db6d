"""A symmetric matrix stored as its lower triangle of square tiles, and its block sums.

Tile ``(I, J)`` for ``I >= J`` holds the entries ``G[i, j]`` with ``i // T = I``
and ``j // T = J`` (``T`` = :data:`TILE`) as a dense T x T array; tile ``t =
I (I + 1) / 2 + J`` of a (tiles, T, T) array. A diagonal tile is stored whole,
both halves. That is half the bytes of the full matrix (plus the diagonal
tiles' upper halves), and every tile is read in one piece.

:func:`tiled_block_sums` computes ``out[b, i] = Σ_{j: labels[j] = b} w_j G[j, i]``
from the tiles in one pass: a tile ``(I, J)`` adds its rows to the columns of
tile-column ``J`` (part 1) and, off the diagonal, its columns to the columns
of tile-row ``I`` (part 2). Taking the tiles by ``I`` ascending, then ``J``
ascending, every output's terms arrive in ascending ``j``, so the result is
bitwise that of summing the full matrix's rows in order. While a tile is
summed, the pass asks the memory for a tile further on (a prefetch hint,
which changes no value).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, cast

import numpy as np
from llvmlite import ir  # type: ignore[import-untyped]
from numba.core import cgutils as _cgutils
from numba.core import types
from numba.extending import intrinsic

from cocreate_ma.agent.kernels.jit import jit

__all__ = ["TILE", "n_tiles", "tiled_block_sums", "tiled_set_lines", "tiled_to_dense"]

cgutils: Any = _cgutils  # numba's code-generation helpers carry no types

#: Tile side: a tile (32 KiB) stays in a core's L1 cache while its columns are read.
TILE = 64


def n_tiles(n: int) -> int:
    """Number of tiles of the lower triangle of an (n, n) matrix."""
    nt = (n + TILE - 1) // TILE
    return nt * (nt + 1) // 2


@jit
def _set(gt: np.ndarray, i: int, j: int, v: float) -> None:
    ti, tj = i // TILE, j // TILE
    if ti >= tj:
        gt[ti * (ti + 1) // 2 + tj, i % TILE, j % TILE] = v
    else:
        gt[tj * (tj + 1) // 2 + ti, j % TILE, i % TILE] = v


@jit
def _set_lines(gt: np.ndarray, idx: np.ndarray, rows: np.ndarray) -> None:
    for r in range(len(idx)):
        i = idx[r]
        line = rows[r]
        for j in range(len(line)):
            _set(gt, i, j, line[j])
            _set(gt, j, i, line[j])


def tiled_set_lines(gt: np.ndarray, idx: np.ndarray, rows: np.ndarray) -> None:
    """Set row and column ``idx[r]`` of the tiled matrix to ``rows[r]`` (its first entries)."""
    _set_lines(
        gt,
        np.ascontiguousarray(idx, dtype=np.intp),
        np.ascontiguousarray(np.atleast_2d(rows), dtype=np.float64),
    )


def _prefetch_intrinsic(
    typingctx: object, arr: types.Type, idx: types.Type
) -> tuple[object, object]:
    """Hint the CPU to bring ``arr[idx]``'s cache line in (no effect on any value)."""

    def codegen(context: Any, builder: Any, signature: Any, args: Any) -> Any:
        aryty = signature.args[0]
        ary = context.make_array(aryty)(context, builder, args[0])
        ptr = cgutils.get_item_pointer(context, builder, aryty, ary, [args[1]], wraparound=False)
        i8p = builder.bitcast(ptr, ir.IntType(8).as_pointer())
        i32 = ir.IntType(32)
        fnty = ir.FunctionType(ir.VoidType(), [i8p.type, i32, i32, i32])
        fn = cgutils.get_or_insert_function(builder.module, fnty, "llvm.prefetch.p0")
        # read, keep in all cache levels, data cache
        builder.call(fn, [i8p, ir.Constant(i32, 0), ir.Constant(i32, 3), ir.Constant(i32, 1)])
        return context.get_dummy_value()

    return types.void(arr, idx), codegen


# Called from compiled code only.
_prefetch: Callable[[np.ndarray, int], None] = cast(Any, intrinsic(_prefetch_intrinsic))
#: Tiles ahead that a tile's pass asks the memory for (while its columns are summed).
_AHEAD = 2


@jit
def _block_sums(gt: np.ndarray, labels: np.ndarray, w: np.ndarray, out: np.ndarray) -> None:
    out[:, :] = 0.0
    flat = gt.reshape(-1)
    size = flat.size
    nt = len(w) // TILE
    for ti in range(nt):
        i0 = ti * TILE
        base = ti * (ti + 1) // 2
        for tj in range(ti + 1):
            j0 = tj * TILE
            t = gt[base + tj]
            # The tile _AHEAD on, one of its rows per row or column of this one
            # (the hardware's prefetcher alone leaves the loads waiting).
            here = (base + tj) * TILE * TILE
            ahead = here + _AHEAD * TILE * TILE
            # Part 1: the tile's rows (samples i0 + k) into columns j0 ... j0 + T.
            for k in range(TILE):
                c = w[i0 + k]
                o = out[labels[i0 + k], j0 : j0 + TILE]
                tr = t[k]
                for j in range(TILE):
                    o[j] = o[j] + c * tr[j]
                if tj == ti and ahead + k * TILE < size:
                    for q in range(0, TILE, 8):
                        _prefetch(flat, ahead + k * TILE + q)
            if tj < ti:
                # Part 2: its columns (samples j0 + j) into columns i0 ... i0 + T.
                for j in range(TILE):
                    c = w[j0 + j]
                    o = out[labels[j0 + j], i0 : i0 + TILE]
                    if ahead + j * TILE < size:
                        for q in range(0, TILE, 8):
                            _prefetch(flat, ahead + j * TILE + q)
                    # A constant stride, so that the column is read with gathers.
                    for k in range(TILE):
                        o[k] = o[k] + c * flat[here + j + k * TILE]


def tiled_block_sums(gt: np.ndarray, labels: np.ndarray, w: np.ndarray, n_rows: int) -> np.ndarray:
    """``out[b, i] = Σ_j [labels[j] = b] w_j G[j, i]``, the ``j`` in ascending order.

    Args:
        gt: The tiles (see the module doc), at least those of the first ``len(w)`` rows.
        labels: (n,) output row of each sample, in ``[0, n_rows]``; row
            ``n_rows`` is a scratch row for samples to leave out (give them ``w = 0``).
        w: (n,) weights.
        n_rows: Number of output rows.

    Returns:
        (n_rows, n rounded up to whole tiles): the block sums; the columns
        beyond ``n`` belong to no sample (left so that the rows stay
        contiguous, without a copy).
    """
    n = len(w)
    pad = -n % TILE
    lab = np.concatenate([np.asarray(labels, dtype=np.intp), np.full(pad, n_rows, np.intp)])
    wp = np.concatenate([np.asarray(w, dtype=np.float64), np.zeros(pad)])
    out = np.empty((n_rows + 1, n + pad))
    _block_sums(gt, lab, wp, out)
    return out[:n_rows]


def tiled_to_dense(gt: np.ndarray, n: int) -> np.ndarray:
    """The (n, n) matrix the tiles hold."""
    nt = (n + TILE - 1) // TILE
    full = np.zeros((nt * TILE, nt * TILE))
    for ti in range(nt):
        for tj in range(ti + 1):
            t = gt[ti * (ti + 1) // 2 + tj]
            full[ti * TILE : (ti + 1) * TILE, tj * TILE : (tj + 1) * TILE] = t
            if tj < ti:
                full[tj * TILE : (tj + 1) * TILE, ti * TILE : (ti + 1) * TILE] = t.T
    return full[:n, :n]

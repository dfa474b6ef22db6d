"""The two forms in which a block of the pooled memory keeps its cached Gram matrices.

A block is one action's samples (:mod:`cocreate_ma.agent.memory.blocks`).
Small blocks sit in a :class:`Bucket`: blocks of one padded width, stacked
and zero-padded so that one batched matrix product serves them all; widths
grow by about 1.25 (:func:`next_width`) so padding stays small even when a
few actions hold most samples. A large block is :class:`Packed`: its Gram
matrix is kept as its lower triangle row by row and multiplied with BLAS's
symmetric packed product (``dspmv``), which reads half the entries. Large
blocks are bound by memory traffic, small ones by per-call overhead, hence
the two forms.
"""

from __future__ import annotations

import math

import numpy as np

from cocreate_ma.agent import kernels as fx

__all__ = ["MIN_WIDTH", "Bucket", "Packed", "next_width", "tri"]

#: The narrowest bucket.
MIN_WIDTH = 8


def next_width(width: int) -> int:
    """Padded block width after ``width``: about 1.25 times, a multiple of 8."""
    return max(MIN_WIDTH, -(-math.ceil(1.25 * width) // 8) * 8)


class Bucket:
    """Blocks of one padded width, stacked for one batched product each.

    Row ``r`` holds one action's block: ``actions[r]``, its sample slots
    ``idx[r]`` (``pad`` beyond the block's size), its Gram matrix
    ``gram[r]`` and its prior-point Gram ``pgram[r]``, zero beyond its size.

    Args:
        width: The padded width of every block in the bucket.
        n_prior: Number of prior quadrature points (rows of ``pgram[r]``).
        pad: The padding dummy's slot.
    """

    def __init__(self, width: int, n_prior: int, pad: int) -> None:
        self.width = width
        self.pad = pad
        self.k = 0
        self.actions = np.zeros(4, dtype=np.intp)
        self.idx = np.full((4, width), pad, dtype=np.intp)
        self.gram = np.zeros((4, width, width))
        self.pgram = np.zeros((4, n_prior, width))

    def add_row(self, action: int) -> int:
        """Take an empty row for ``action``'s block (growing the stack); return its index."""
        if self.k == len(self.actions):
            grow = len(self.actions)
            self.actions = np.concatenate([self.actions, np.zeros(grow, np.intp)])
            self.idx = np.concatenate([self.idx, np.full((grow, self.width), self.pad, np.intp)])
            self.gram = np.concatenate([self.gram, np.zeros((grow, *self.gram.shape[1:]))])
            self.pgram = np.concatenate([self.pgram, np.zeros((grow, *self.pgram.shape[1:]))])
        row = self.k
        self.actions[row] = action
        self.idx[row] = self.pad
        self.gram[row] = 0.0
        self.pgram[row] = 0.0
        self.k += 1
        return row

    def remove_row(self, row: int) -> int:
        """Remove ``row`` by moving the last row into it; return the moved action or -1."""
        last = self.k - 1
        moved = -1
        if row != last:
            for arr in (self.actions, self.idx, self.gram, self.pgram):
                arr[row] = arr[last]
            moved = int(self.actions[row])
        self.k -= 1
        return moved


def tri(n: int) -> int:
    """Entries of the lower triangle of an ``n`` x ``n`` matrix: where packed row ``n`` starts."""
    return n * (n + 1) // 2


class Packed:
    """One action's block with its Gram matrix packed: row ``i`` holds ``G[i, :i+1]``.

    Args:
        n_prior: Number of prior quadrature points (rows of ``pgram``).
        size: Entries to make room for.
    """

    def __init__(self, n_prior: int, size: int) -> None:
        self.idx = np.zeros(size, dtype=np.intp)
        self.gp = np.zeros(tri(size))
        self.pgram = np.zeros((n_prior, size))

    def reserve(self, n: int) -> None:
        """Make room for ``n`` entries (at least doubling), keeping those held."""
        size = len(self.idx)
        if n <= size:
            return
        new = max(n, 2 * size)
        idx, gp, pgram = (
            np.zeros(new, np.intp),
            np.zeros(tri(new)),
            np.zeros((len(self.pgram), new)),
        )
        idx[:size], gp[: tri(size)], pgram[:, :size] = self.idx, self.gp, self.pgram
        self.idx, self.gp, self.pgram = idx, gp, pgram

    def set_full(self, n: int, gram: np.ndarray) -> None:
        """Store the (n, n) symmetric ``gram``."""
        rows, cols = np.tril_indices(n)
        self.gp[: tri(n)] = gram[rows, cols]

    def full(self, n: int) -> np.ndarray:
        """The (n, n) Gram matrix."""
        out = np.zeros((n, n))
        rows, cols = np.tril_indices(n)
        out[rows, cols] = self.gp[: tri(n)]
        out[cols, rows] = self.gp[: tri(n)]
        return out

    def remove(self, p: int, last: int) -> None:
        """Move entry ``last`` into position ``p`` (``last`` then drops off the end)."""
        if p == last:
            return
        row_last = self.gp[tri(last) : tri(last) + last + 1].copy()
        self.gp[tri(p) : tri(p) + p] = row_last[:p]
        self.gp[tri(p) + p] = 1.0
        below = np.arange(p + 1, last)
        self.gp[below * (below + 1) // 2 + p] = row_last[below]
        self.idx[p] = self.idx[last]
        self.pgram[:, p] = self.pgram[:, last]

    def products(self, n: int, pi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``(G @ π, prior Gram @ π)`` for the block's ``n`` entries."""
        q = fx.packed_symv(n, self.gp[: tri(n)], pi)
        return q, fx.matvec(self.pgram[:, :n], pi)

"""Remembered samples grouped by action, with cached response Gram matrices.

With exact action matching, the conditional of action ``a`` only involves the
samples taken with ``a``, so each action's samples form a *block* whose
response Gram matrix ``G_ij = exp(-|zr_i - zr_j|² / 2)`` does not depend on the
context and is cached (one row/column per added sample, O(n_a)). A block sits
in a *bucket* of blocks of similar size, stacked for one batched product,
until it holds :data:`PACK_MIN` samples; then it is *packed* (the two forms:
:mod:`cocreate_ma.agent.memory.block_forms`). Which form a block has depends
only on its size.

For the element-wise work the rows of all blocks (padded, for buckets) are
laid end to end in one flat *layout*; per-action sums are segment reductions
over it. Padding entries point at a dummy slot whose log weight is ``-inf``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from cocreate_ma.agent import kernels as fx
from cocreate_ma.agent.actions import N_ACTIONS
from cocreate_ma.agent.memory.block_forms import Bucket, Packed, next_width, tri

__all__ = ["PACK_MIN", "BlockStore", "Layout", "gram_rows"]

#: Blocks of at least this many samples are packed (a width of the bucket sequence).
PACK_MIN = 96


def gram_rows(z: np.ndarray, rows: np.ndarray) -> np.ndarray:
    """Unnormalised kernel ``exp(-|rows_i - z_j|² / 2)``, shape (len(rows), len(z)).

    Written as an explicit difference so that a block's Gram matrix is bitwise
    the same whether built incrementally or in one go.
    """
    out: np.ndarray = fx.exp(-0.5 * ((rows[:, None, :] - z[None, :, :]) ** 2).sum(axis=2))
    return out


@dataclass(frozen=True)
class Layout:
    """The padded rows of all non-empty blocks, end to end.

    Attributes:
        idx: (T,) sample slot of every entry (the dummy slot for padding).
        starts: (R,) offset of each row (one row per non-empty action).
        row_of: (T,) row of every entry.
        actions: (R,) action of each row.
        segments: ``(bucket, offset, k)`` per bucket: its ``k`` rows start at ``offset``.
        packed: ``(block, offset, n)`` per packed block, after the buckets' rows.
    """

    idx: np.ndarray
    starts: np.ndarray
    row_of: np.ndarray
    actions: np.ndarray
    segments: tuple[tuple[Bucket, int, int], ...]
    packed: tuple[tuple[Packed, int, int], ...]


class BlockStore:
    """Per-action blocks of sample slots with their cached Gram matrices.

    Args:
        capacity: Number of sample slots; slot ``capacity`` is the padding dummy.
        n_prior: Number of prior quadrature points (columns of the prior Gram).
    """

    def __init__(self, capacity: int, n_prior: int) -> None:
        self.pad = capacity
        self.n_prior = n_prior
        self.n = np.zeros(N_ACTIONS, dtype=np.intp)
        self._width = np.zeros(N_ACTIONS, dtype=np.intp)
        self._row = np.zeros(N_ACTIONS, dtype=np.intp)
        self._pos = np.zeros(capacity + 1, dtype=np.intp)
        self._buckets: dict[int, Bucket] = {}
        self._packed: dict[int, Packed] = {}
        self._layout: Layout | None = None

    def members(self, action: int) -> np.ndarray:
        """Return the slots of ``action``'s samples, in block order."""
        n = int(self.n[action])
        if not n:
            return np.zeros(0, dtype=np.intp)
        if action in self._packed:
            return self._packed[action].idx[:n]
        return self._buckets[int(self._width[action])].idx[int(self._row[action]), :n]

    def block_products(self, action: int, pi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``(G @ π, prior Gram @ π)`` of ``action``'s block, π over its members."""
        n = int(self.n[action])
        if action in self._packed:
            return self._packed[action].products(n, pi)
        bucket = self._buckets[int(self._width[action])]
        row = int(self._row[action])
        out: tuple[np.ndarray, np.ndarray] = (
            fx.matvec(bucket.gram[row, :n, :n], pi),
            fx.matvec(bucket.pgram[row, :, :n], pi),
        )
        return out

    def _pack(self, action: int) -> None:
        """Move ``action``'s block from its bucket to a packed block."""
        n = int(self.n[action])
        bucket = self._buckets[int(self._width[action])]
        row = int(self._row[action])
        block = Packed(self.n_prior, 2 * n)
        block.idx[:n] = bucket.idx[row, :n]
        block.set_full(n, bucket.gram[row, :n, :n])
        block.pgram[:, :n] = bucket.pgram[row, :, :n]
        self._detach(action)
        self._packed[action] = block

    def _unpack(self, action: int) -> None:
        """Move ``action``'s packed block back into a bucket."""
        n = int(self.n[action])
        block = self._packed.pop(action)
        bucket = self._attach(action, PACK_MIN)
        row = int(self._row[action])
        bucket.idx[row, :n] = block.idx[:n]
        bucket.gram[row, :n, :n] = block.full(n)
        bucket.pgram[row, :, :n] = block.pgram[:, :n]

    def _bucket(self, width: int) -> Bucket:
        if width not in self._buckets:
            self._buckets[width] = Bucket(width, self.n_prior, self.pad)
        return self._buckets[width]

    def _detach(self, action: int) -> None:
        bucket = self._buckets[int(self._width[action])]
        moved = bucket.remove_row(int(self._row[action]))
        if moved >= 0:
            self._row[moved] = self._row[action]
        self._width[action] = 0

    def _attach(self, action: int, width: int) -> Bucket:
        bucket = self._bucket(width)
        self._row[action] = bucket.add_row(action)
        self._width[action] = width
        return bucket

    def append(
        self, action: int, slot: int, zr: np.ndarray | None = None, zp: np.ndarray | None = None
    ) -> None:
        """Add ``slot`` to ``action``'s block; fill its Gram row from ``zr``, ``zp`` if given."""
        n = int(self.n[action])
        if action in self._packed:
            self._append_packed(action, slot, zr, zp)
            return
        width = int(self._width[action])
        if width == 0 or n == width:
            old = self._buckets.get(width)
            orow = int(self._row[action])
            if old is not None:
                saved = (old.idx[orow, :n].copy(), old.gram[orow, :n, :n].copy())
                saved_p = old.pgram[orow, :, :n].copy()
                self._detach(action)
            new = self._attach(action, next_width(width))
            if old is not None:
                row = int(self._row[action])
                new.idx[row, :n], new.gram[row, :n, :n] = saved
                new.pgram[row, :, :n] = saved_p
        bucket = self._buckets[int(self._width[action])]
        row = int(self._row[action])
        members = bucket.idx[row, :n]
        bucket.idx[row, n] = slot
        if zr is not None and zp is not None:
            g = gram_rows(zr[members], zr[slot : slot + 1])[0]
            bucket.gram[row, n, :n] = g
            bucket.gram[row, :n, n] = g
            bucket.gram[row, n, n] = 1.0
            bucket.pgram[row, :, n] = gram_rows(zp, zr[slot : slot + 1])[0]
        self._pos[slot] = n
        self.n[action] = n + 1
        if n + 1 >= PACK_MIN:
            self._pack(action)
        self._layout = None

    def _append_packed(
        self, action: int, slot: int, zr: np.ndarray | None, zp: np.ndarray | None
    ) -> None:
        n = int(self.n[action])
        block = self._packed[action]
        block.reserve(n + 1)
        if zr is not None and zp is not None:
            row = gram_rows(zr[block.idx[:n]], zr[slot : slot + 1])[0]
            block.gp[tri(n) : tri(n) + n] = row
            block.gp[tri(n) + n] = 1.0
            block.pgram[:, n] = gram_rows(zp, zr[slot : slot + 1])[0]
        block.idx[n] = slot
        self._pos[slot] = n
        self.n[action] = n + 1
        self._layout = None

    def remove(self, action: int, slot: int) -> None:
        """Remove ``slot`` from ``action``'s block (the block's last sample fills the hole)."""
        if action in self._packed:
            p, last = int(self._pos[slot]), int(self.n[action]) - 1
            block = self._packed[action]
            block.remove(p, last)
            if p != last:
                self._pos[block.idx[p]] = p
            self.n[action] = last
            if last < PACK_MIN:
                self._unpack(action)
            self._layout = None
            return
        bucket = self._buckets[int(self._width[action])]
        row = int(self._row[action])
        p, last = int(self._pos[slot]), int(self.n[action]) - 1
        if p != last:
            moved = int(bucket.idx[row, last])
            bucket.idx[row, p] = moved
            bucket.gram[row, [p, last], :] = bucket.gram[row, [last, p], :]
            bucket.gram[row, :, [p, last]] = bucket.gram[row, :, [last, p]]
            bucket.pgram[row, :, p] = bucket.pgram[row, :, last]
            self._pos[moved] = p
        bucket.idx[row, last] = self.pad
        bucket.gram[row, last, :] = 0.0
        bucket.gram[row, :, last] = 0.0
        bucket.pgram[row, :, last] = 0.0
        self.n[action] = last
        if last == 0:
            self._detach(action)
        self._layout = None

    def refill(self, zr: np.ndarray, zp: np.ndarray) -> None:
        """Recompute every block's Gram matrices from whitened responses ``zr``."""
        for bucket in self._buckets.values():
            for row in range(bucket.k):
                n = int(self.n[bucket.actions[row]])
                z = zr[bucket.idx[row, :n]]
                bucket.gram[row] = 0.0
                bucket.gram[row, :n, :n] = gram_rows(z, z)
                bucket.pgram[row] = 0.0
                bucket.pgram[row, :, :n] = gram_rows(z, zp)
        for action, block in self._packed.items():
            n = int(self.n[action])
            z = zr[block.idx[:n]]
            block.set_full(n, gram_rows(z, z))
            block.pgram[:, :n] = gram_rows(z, zp)

    def layout(self) -> Layout:
        """Return the flat layout of the current blocks (cached until they change)."""
        if self._layout is None:
            segments, idx, actions, offset = [], [], [], 0
            for width in sorted(self._buckets):
                bucket = self._buckets[width]
                if bucket.k:
                    segments.append((bucket, offset, bucket.k))
                    idx.append(bucket.idx[: bucket.k].ravel())
                    actions.append(bucket.actions[: bucket.k])
                    offset += bucket.k * width
            packed = []
            for action in sorted(self._packed):
                n = int(self.n[action])
                packed.append((self._packed[action], offset, n))
                idx.append(self._packed[action].idx[:n])
                actions.append(np.asarray([action], dtype=np.intp))
                offset += n
            widths = [np.full(b.k, b.width) for b, _, _ in segments]
            widths += [np.asarray([n]) for _, _, n in packed]
            w = np.concatenate([np.zeros(0, np.intp), *widths])
            starts = (
                np.concatenate([[0], np.cumsum(w)[:-1]]).astype(np.intp)
                if len(w)
                else np.zeros(0, np.intp)
            )
            row_of = np.repeat(np.arange(len(w)), w)
            self._layout = Layout(
                idx=np.concatenate([np.zeros(0, np.intp), *idx]),
                starts=starts,
                row_of=row_of,
                actions=np.concatenate([np.zeros(0, np.intp), *actions]),
                segments=tuple(segments),
                packed=tuple(packed),
            )
        return self._layout

    @staticmethod
    def apply_gram(layout: Layout, pi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Return ``(G @ π per block, flat (T,); prior Gram @ π, (R, n_prior))``."""
        q = np.empty_like(pi)
        qp = []
        for bucket, off, k in layout.segments:
            seg = pi[off : off + k * bucket.width].reshape(k, bucket.width, 1)
            q[off : off + k * bucket.width] = fx.batched_matvec(bucket.gram[:k], seg).ravel()
            qp.append(fx.batched_matvec(bucket.pgram[:k], seg))
        for block, off, n in layout.packed:
            q[off : off + n], qp_row = block.products(n, pi[off : off + n])
            qp.append(qp_row[None, :])
        return q, np.concatenate(qp) if qp else np.zeros((0, 0))

    def state_dict(self) -> dict[str, np.ndarray]:
        """Return the block layout (not the Gram matrices) as numpy arrays."""
        widths = sorted(w for w, b in self._buckets.items() if b.k)
        buckets = [self._buckets[w] for w in widths]
        packed = sorted(self._packed)
        return {
            "block_n": self.n.copy(),
            "block_members": np.concatenate(
                [np.zeros(0, np.intp)]
                + [b.idx[r, : self.n[b.actions[r]]] for b in buckets for r in range(b.k)]
            ),
            "bucket_widths": np.asarray(widths, dtype=np.intp),
            "bucket_sizes": np.asarray([b.k for b in buckets], dtype=np.intp),
            "bucket_actions": np.concatenate(
                [np.zeros(0, np.intp)] + [b.actions[: b.k] for b in buckets]
            ),
            "packed_actions": np.asarray(packed, dtype=np.intp),
            "packed_members": np.concatenate(
                [np.zeros(0, np.intp)] + [self._packed[a].idx[: self.n[a]] for a in packed]
            ),
        }

    def load_state_dict(self, state: dict[str, np.ndarray], zr: np.ndarray, zp: np.ndarray) -> None:
        """Restore a layout saved by :meth:`state_dict` and rebuild its Gram matrices."""
        self.n = state["block_n"].astype(np.intp)
        members, acts, offset = state["block_members"], state["bucket_actions"], 0
        for width, size in zip(state["bucket_widths"], state["bucket_sizes"], strict=True):
            for action in acts[:size]:
                bucket = self._attach(int(action), int(width))
                nb = int(self.n[action])
                bucket.idx[int(self._row[action]), :nb] = members[offset : offset + nb]
                self._pos[members[offset : offset + nb]] = np.arange(nb)
                offset += nb
            acts = acts[size:]
        offset = 0
        members = state.get("packed_members", np.zeros(0, np.intp))
        for action in state.get("packed_actions", np.zeros(0, np.intp)):
            nb = int(self.n[action])
            block = Packed(self.n_prior, 2 * nb)
            block.idx[:nb] = members[offset : offset + nb]
            self._pos[block.idx[:nb]] = np.arange(nb)
            self._packed[int(action)] = block
            offset += nb
        # A state saved before packing existed keeps large blocks in buckets.
        for action in np.flatnonzero((self.n >= PACK_MIN) & (self._width > 0)):
            self._pack(int(action))
        self.refill(zr, zp)
        self._layout = None

"""The trajectory writer's rows in memory, by column, until they become a table.

A row is its float64 columns (most of them: the state, the actions, the
players' numeric infos) and the rest (the step, the two info texts, the
holder, whether the ball is on the floor, the events). The floats of each
row go into one row of a growing two-dimensional array, the rest into one
tuple: a row as a tuple of sixty Python objects, transposed into lists when
a part is written, cost more than the physics of a fast session.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
import pyarrow as pa

from cocreate_ma.record.arrow_columns import column

__all__ = ["RowBuffer"]

_FLOAT64 = pa.float64()
#: Rows the first array holds; it doubles when full.
_FIRST_CAPACITY = 1024


class RowBuffer:
    """Rows of ``schema``, by column: :meth:`add` one, :meth:`table` them all.

    Args:
        schema: The rows' schema. Its float64 columns are the ``floats`` of
            :meth:`add`, in schema order; the others are its ``others``.
    """

    def __init__(self, schema: pa.Schema) -> None:
        self.schema = schema
        self._float_at = [i for i, f in enumerate(schema) if f.type == _FLOAT64]
        self._other_at = [i for i, f in enumerate(schema) if f.type != _FLOAT64]
        self._floats = np.empty((_FIRST_CAPACITY, len(self._float_at)))
        self._others: list[tuple[Any, ...]] = []

    def __len__(self) -> int:
        return len(self._others)

    def add(self, floats: Sequence[float], others: tuple[Any, ...]) -> None:
        """Keep one row: its float64 values and its other values, each in schema order."""
        n = len(self._others)
        if n == len(self._floats):
            grown = np.empty((2 * n, self._floats.shape[1]))
            grown[:n] = self._floats
            self._floats = grown
        self._floats[n] = floats
        self._others.append(others)

    def named(self, floats: Sequence[float], others: tuple[Any, ...]) -> dict[str, Any]:
        """The row of these values, column name -> value (as :meth:`add` would keep it)."""
        names = self.schema.names
        row = {names[i]: v for i, v in zip(self._float_at, floats, strict=True)}
        row |= {names[i]: v for i, v in zip(self._other_at, others, strict=True)}
        return {name: row[name] for name in names}

    def table(self) -> pa.Table:
        """The rows kept so far, as a table of ``schema``."""
        n = len(self._others)
        if not n:
            return self.schema.empty_table()
        arrays: list[pa.Array | None] = [None] * len(self.schema)
        by_column = self._floats[:n].T.copy()  # each column's values contiguous
        for i, values in zip(self._float_at, by_column, strict=True):
            arrays[i] = pa.Array.from_buffers(_FLOAT64, n, [None, pa.py_buffer(values)])
        for i, values in zip(self._other_at, zip(*self._others, strict=True), strict=True):
            arrays[i] = column(self.schema.field(i).type, values)
        return pa.Table.from_arrays(arrays, schema=self.schema)

    def clear(self) -> None:
        """Forget the rows kept (the array stays, for the next ones)."""
        self._others = []

"""Arrow arrays from Python values and numpy arrays through buffers, without pandas.

``pyarrow.array`` on a Python sequence imports pandas on its first call (to
check whether the values are pandas objects): half a second, which a
session's first part file used to pay. The record's columns have few types,
and :func:`column` builds each from numpy buffers, to the same array
``pyarrow.array(values, type=kind)`` gives: ``None`` becomes null;
:func:`from_numpy` does the same for a numpy array.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
import pyarrow as pa

__all__ = ["column", "from_numpy"]

# By type id: comparing DataType objects costs more than building a column.
_NUMPY = {
    pa.float64().id: np.float64,
    pa.int64().id: np.int64,
    pa.int32().id: np.int32,
    pa.int8().id: np.int8,
}
_BOOL, _STRING = pa.bool_().id, pa.string().id
_LIST, _STRUCT = pa.list_(pa.int8()).id, pa.struct([]).id


def _bits(flags: Sequence[bool] | np.ndarray) -> pa.Buffer:
    return pa.py_buffer(np.packbits(np.asarray(flags, dtype=bool), bitorder="little"))


def column(kind: pa.DataType, values: Sequence[Any]) -> pa.Array:
    """The array of ``values`` of type ``kind`` (float64, int64/32/8, bool, string, list, struct).

    Raises:
        TypeError: ``kind`` is none of those types.
    """
    n, kind_id = len(values), kind.id
    valid: pa.Buffer | None = None
    if None in values:  # plain values: no __eq__ surprises
        valid = _bits([v is not None for v in values])
        values = [_filler(kind) if v is None else v for v in values]
    if kind_id in _NUMPY:
        data = np.array(values, dtype=_NUMPY[kind_id])
        return pa.Array.from_buffers(kind, n, [valid, pa.py_buffer(data)])
    if kind_id == _BOOL:
        return pa.Array.from_buffers(kind, n, [valid, _bits(values)])
    if kind_id == _STRING:
        encoded = [v.encode() for v in values]
        offsets = np.zeros(n + 1, dtype=np.int32)
        np.cumsum([len(b) for b in encoded], out=offsets[1:])
        buffers = [valid, pa.py_buffer(offsets), pa.py_buffer(b"".join(encoded))]
        return pa.Array.from_buffers(kind, n, buffers)
    if kind_id == _LIST:
        offsets = np.zeros(n + 1, dtype=np.int32)
        np.cumsum([len(v) for v in values], out=offsets[1:])
        items = column(kind.value_type, [x for v in values for x in v])
        return pa.Array.from_buffers(kind, n, [valid, pa.py_buffer(offsets)], children=[items])
    if kind_id == _STRUCT:
        fields = [kind.field(i) for i in range(kind.num_fields)]
        children = [column(f.type, [v[f.name] for v in values]) for f in fields]
        return pa.Array.from_buffers(kind, n, [valid], children=children)
    raise TypeError(f"no column of type {kind}")


def from_numpy(values: np.ndarray) -> pa.Array:
    """The array of a 1-D numpy array of a numeric or bool dtype (no nulls).

    Raises:
        TypeError: Another dtype.
    """
    values = np.ascontiguousarray(values)
    if values.dtype == np.bool_:
        return pa.Array.from_buffers(pa.bool_(), len(values), [None, _bits(values)])
    if values.dtype.kind not in "iuf":
        raise TypeError(f"no column from dtype {values.dtype}")
    kind = pa.from_numpy_dtype(values.dtype)
    return pa.Array.from_buffers(kind, len(values), [None, pa.py_buffer(values)])


def _filler(kind: pa.DataType) -> Any:
    """A placeholder of the right type under a null."""
    if kind.id == _LIST:
        return []
    if kind.id == _STRUCT:
        return {kind.field(i).name: None for i in range(kind.num_fields)}
    return "" if kind.id == _STRING else 0

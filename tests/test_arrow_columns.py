"""Arrow columns built from buffers equal pyarrow's own conversion."""

from __future__ import annotations

import math

import numpy as np
import pyarrow as pa
import pytest

from cocreate_ma.record.arrow_columns import column, from_numpy
from cocreate_ma.record.schema import EVENT_TYPE

EVENT = {"t_s": 1.0, "kind": "grasp", "subject": "ball", "seat": None, "x_m": 0.1}
EVENT |= {"z_m": 0.2, "vx_m_s": -0.0, "vz_m_s": math.nan}

CASES = [
    (pa.float64(), [1.0, None, math.nan, -0.0, math.inf, 3]),
    (pa.int8(), [1, None, -128, 127]),
    (pa.int32(), [0, 2**31 - 1, -(2**31)]),
    (pa.int64(), []),
    (pa.bool_(), [True, False, None, True, False, False, True, True, True]),
    (pa.string(), ["a", "é ü", "", None, '{"k": 1}']),
    (pa.list_(EVENT_TYPE), [[], [EVENT, {**EVENT, "seat": 1}], None, []]),
    (EVENT_TYPE, [EVENT, None]),
]


def same(a: pa.Array, b: pa.Array) -> bool:
    return (
        a.type == b.type
        and a.null_count == b.null_count
        and repr(a.to_pylist()) == repr(b.to_pylist())
    )


@pytest.mark.parametrize(("kind", "values"), CASES, ids=[str(k)[:20] for k, _ in CASES])
def test_a_column_is_what_pyarrow_makes_of_the_values(kind, values):
    got = column(kind, values)
    got.validate(full=True)
    assert same(got, pa.array(values, type=kind))


@pytest.mark.parametrize(
    "values",
    [
        np.arange(5, dtype=np.int8),
        np.array([1.5, np.nan], np.float32),
        np.arange(9.0)[::2],
        np.array([True, False, True]),
        np.arange(4, dtype=np.int16),
    ],
    ids=["int8", "float32", "strided", "bool", "int16"],
)
def test_a_numpy_column_is_what_pyarrow_makes_of_it(values):
    got = from_numpy(values)
    got.validate(full=True)
    assert same(got, pa.array(values))


def test_other_types_are_refused():
    with pytest.raises(TypeError, match="no column"):
        column(pa.date32(), [1])
    with pytest.raises(TypeError, match="no column"):
        from_numpy(np.array(["a"]))

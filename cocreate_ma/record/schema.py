"""The columns of a trajectory's rows: their Arrow schema and how values are encoded.

:func:`schema` lays out the columns (listed in
:mod:`cocreate_ma.record.trajectory`) for players that declare
``info_fields``; :data:`EVENT_TYPE` is the struct of one event and
:data:`POSTURE` names a posture's three columns. A player's
``Decision.info`` is split between its JSON text (:func:`to_json`) and its
numeric columns by :func:`split_info`, and put back together by
:func:`info_of`.
"""

from __future__ import annotations

import functools
import json
import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
import pyarrow as pa

POSTURE = ("reach", "height", "grasp")
EVENT_TYPE = pa.struct(
    [
        ("t_s", pa.float64()),
        ("kind", pa.string()),
        ("subject", pa.string()),
        ("seat", pa.int8()),
        ("x_m", pa.float64()),
        ("z_m", pa.float64()),
        ("vx_m_s", pa.float64()),
        ("vz_m_s", pa.float64()),
    ]
)


def _json_default(value: Any) -> Any:
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, tuple | set | frozenset):
        return list(value)
    return repr(value)


def to_json(value: Any) -> str:
    """JSON text of ``value``; numpy values become plain numbers and lists."""
    return json.dumps(value, default=_json_default, sort_keys=True, allow_nan=True)


def split_info(
    info: Mapping[str, Any], fields: Sequence[str]
) -> tuple[dict[str, Any], list[float]]:
    """The part of ``info`` for the JSON text, and the values of the columns ``fields``.

    A declared key whose value is a finite ``float`` goes to its column only;
    everything else (other keys, ints, strings, NaN) stays in the JSON, so
    :func:`info_of` gives back ``info`` exactly.
    """
    found: list[Any] = list(map(info.get, fields)) if type(info) is dict else [None]
    if set(map(type, found)) <= _FLOAT:  # the usual info: every declared value a float
        total = sum(found, 0.0)  # finite only if every value is (or it overflows: slow path)
        if total - total == 0.0:
            declared = _declared(tuple(fields))
            if len(info) == len(declared):  # each declared key found: nothing else
                return {}, found
            return {k: v for k, v in info.items() if k not in declared}, found
    rest = dict(info)
    values: list[float] = []
    for key in fields:
        value = rest.get(key)
        if type(value) is float:
            values.append(value)
            if value - value == 0.0:  # finite: inf - inf and nan - nan are nan
                del rest[key]
        else:
            values.append(_number(value))
    return rest, values


_FLOAT = frozenset((float,))


@functools.lru_cache(maxsize=64)
def _declared(fields: tuple[str, ...]) -> frozenset[str]:
    return frozenset(fields)


def info_of(text: str, columns: Mapping[str, float]) -> dict[str, Any]:
    """A row's ``Decision.info`` from its JSON text and its info columns (key -> value)."""
    info: dict[str, Any] = json.loads(text)
    for key, value in columns.items():
        if key not in info and value is not None and math.isfinite(value):
            info[key] = value
    return info


def _number(value: Any) -> float:
    try:
        return float(value)
    except (TypeError, ValueError):
        return math.nan


def schema(info_fields: Sequence[Sequence[str]]) -> pa.Schema:
    """The Parquet schema for players that declare ``info_fields`` (one per seat)."""
    fields: list[tuple[str, pa.DataType]] = [("step", pa.int32()), ("t_s", pa.float64())]
    for s in (0, 1):
        p = f"seat{s}_"
        fields += [(p + n, pa.float64()) for n in POSTURE]
        fields += [(p + "reach_vel", pa.float64()), (p + "height_vel", pa.float64())]
        fields += [(p + n, pa.float64()) for n in ("x_m", "z_m", "vx_m_s", "vz_m_s")]
        fields += [(p + "action_" + n, pa.float64()) for n in POSTURE]
        fields += [(p + "info", pa.string())]
        fields += [(p + key, pa.float64()) for key in info_fields[s]]
    fields += [(n, pa.float64()) for n in ("ball_x_m", "ball_z_m", "ball_vx_m_s", "ball_vz_m_s")]
    fields += [("ball_spin_rad_s", pa.float64()), ("holder", pa.int8())]
    fields += [("ball_on_floor", pa.bool_()), ("events", pa.list_(EVENT_TYPE))]
    return pa.schema(fields)

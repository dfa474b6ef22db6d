"""Trajectory.event_table(): every event as one flat table, seats as integers."""

from __future__ import annotations

import pandas as pd
import pyarrow as pa
import pytest

from cocreate_ma.testing import CLOSED, OPEN, perform

pytestmark = pytest.mark.slow


def test_one_row_per_event_in_order_with_integer_seats():
    handover = [
        (1.0, (0.9, 0.5, CLOSED), (0.9, 0.5, CLOSED)),
        (0.4, (0.9, 0.5, OPEN), (0.9, 0.5, CLOSED)),
        (1.0, (0.2, 0.5, OPEN), (0.2, 0.5, CLOSED)),
    ]
    trajectory = perform(handover)
    table = trajectory.event_table()
    events = trajectory.events
    assert list(table.columns) == [
        "step", "t_s", "seat", "kind", "subject", "x_m", "z_m", "vx_m_s", "vz_m_s"
    ]  # fmt: skip
    assert len(table) == len(events) > 0
    assert isinstance(table["seat"].dtype, pd.Int8Dtype)
    assert [None if pd.isna(s) else int(s) for s in table["seat"]] == [e.seat for e in events]
    assert list(table["kind"]) == [e.kind for e in events]
    assert list(table["t_s"]) == [e.t_s for e in events]
    assert table["t_s"].is_monotonic_increasing
    t_of_step = dict(zip(trajectory.column("step"), trajectory.column("t_s"), strict=True))
    assert all(t_of_step[s] == t for s, t in zip(table["step"], table["t_s"], strict=True))
    ((seat,),) = table.loc[table["kind"] == "grasp", ["seat"]].to_numpy()
    assert seat == 1
    assert table["seat"].isna().any()  # ball events involve no seat


def test_arrow_form_for_polars_and_an_empty_session():
    trajectory = perform([(0.5, (0.3, 0.5, OPEN), (0.3, 0.5, OPEN))], ball_start="middle")
    table = trajectory.event_table(arrow=True)
    assert isinstance(table, pa.Table) and table.schema.field("seat").type == pa.int8()
    still = perform([(0.2, (0.3, 0.5, OPEN), (0.3, 0.5, OPEN))], "middle").event_table()
    assert len(still) == 0 and list(still.columns)[:4] == ["step", "t_s", "seat", "kind"]
    assert isinstance(still["seat"].dtype, pd.Int8Dtype)

"""The paper's indices: trust scale, motivation, habit update and habit over context."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from cocreate_ma.agent.actions import N_ACTIONS
from cocreate_ma.agent.density import KernelMemory, MemoryConfig
from cocreate_ma.agent.indices import (
    HabitTrace,
    act,
    delta_habit,
    linear_h,
    motiv,
    ruled,
    step_h,
    tanh_h,
    trust,
)

finite = st.floats(-50, 50, allow_nan=False)


def test_trust_is_fraction_of_samples_to_the_beta() -> None:
    log_count = np.log(np.array([0.0, 1.0, 5.0, 20.0]) + 1e-300)
    t = trust(log_count, 20, 0.5)
    np.testing.assert_allclose(t, np.sqrt([0.0, 1 / 20, 5 / 20, 1.0]), atol=1e-140)
    assert np.all(np.diff(t) > 0)
    np.testing.assert_array_equal(trust(np.zeros(3), 0, 0.5), 0.0)


def test_trust_does_not_depend_on_context_units() -> None:
    # Rescaling context and bandwidth together changes p(c, a) by s^-d_c but not trust.
    rng = np.random.default_rng(0)
    c, a, r = rng.random((60, 6)), rng.integers(0, 5, 60), rng.random((60, 3))
    stats = []
    for s in (1.0, 40.0):
        cfg = MemoryConfig(capacity=60, context_bandwidth=0.2 * s, response_bandwidth=0.2)
        mem = KernelMemory.from_samples(c * s, a, r, cfg)
        stats.append(mem.evaluate(np.full(6, 0.5) * s))
    np.testing.assert_allclose(
        stats[0].log_density[:5] - stats[1].log_density[:5], 6 * math.log(40.0)
    )
    for beta in (0.2, 0.5):
        np.testing.assert_allclose(
            trust(stats[0].log_count, 60, beta), trust(stats[1].log_count, 60, beta), rtol=1e-9
        )


def test_ruled_and_motiv() -> None:
    info, tr = np.array([1.0, 2.0, 0.0]), np.array([0.5, 0.25, 1.0])
    np.testing.assert_allclose(ruled(info, tr), [0.5, 0.5, 0.0])
    np.testing.assert_allclose(motiv(np.array([2.0]), np.array([math.log(2.0)])), [1.0])


@given(st.floats(0.0, 10.0), st.lists(st.floats(0.0, 20.0), min_size=2, max_size=10))
def test_motiv_falls_as_habit_rises(ruled_value: float, habits: list[float]) -> None:
    h = np.sort(np.asarray(habits))
    m = motiv(np.full(len(h), ruled_value), h)
    assert np.all(np.diff(m) <= 0)
    if ruled_value > 1e-6:
        assert np.all(m[h < h[-1] - 1e-6] > m[-1])


def test_step_h_never_dishabituates() -> None:
    h = step_h(3.0)
    np.testing.assert_array_equal(h(np.array([-1.0, 0.0, 1e-9, 5.0])), [0.0, 0.0, 3.0, 3.0])


@pytest.mark.parametrize("make", [linear_h, tanh_h])
def test_smooth_h_are_monotone_through_zero_and_dishabituate(make: object) -> None:
    h = make(2.0)  # type: ignore[operator]
    x = np.linspace(-5, 5, 101)
    y = h(x)
    assert np.all(np.diff(y) > 0)
    assert h(np.array([0.0]))[0] == 0.0
    assert h(np.array([-1.0]))[0] < 0.0


def test_delta_habit_sign_and_nan() -> None:
    d = delta_habit(np.array([1.0, 1.0, np.nan]), np.array([0.5, 2.0, 0.0]), step_h(1.0))
    np.testing.assert_array_equal(d, [1.0, 0.0, 0.0])


@settings(max_examples=60, deadline=None)
@given(
    st.lists(st.tuples(st.integers(0, 3), st.integers(0, 2), finite), min_size=1, max_size=25),
    st.sampled_from(["step", "linear", "tanh"]),
)
def test_habit_never_negative(events: list[tuple[int, int, float]], kind: str) -> None:
    h = {"step": step_h(3.0), "linear": linear_h(1.0), "tanh": tanh_h(3.0)}[kind]
    trace = HabitTrace(context_dim=2, bandwidth=0.5)
    contexts = np.array([[0.0, 0.0], [0.3, 0.0], [2.0, 2.0], [0.0, 0.4]])
    for ci, a, x in events:
        trace.add(contexts[ci], a, float(h(np.array([x]))[0]))
        for c in contexts:
            assert np.all(trace.habit(c) >= 0.0)


def test_habit_at_a_recurring_context_is_the_papers_clamped_sum() -> None:
    trace = HabitTrace(context_dim=3, bandwidth=0.1)
    c = np.array([0.2, 0.4, 0.6])
    expected = 0.0
    for delta in (3.0, -5.0, 1.0, 1.0, -0.5, 3.0):
        trace.add(c, 7, delta)
        expected = max(0.0, expected + delta)
        assert trace.habit(c)[7] == pytest.approx(expected, abs=1e-12)
    assert np.all(np.delete(trace.habit(c), 7) == 0.0)


def test_habit_spreads_over_nearby_contexts_only() -> None:
    trace = HabitTrace(context_dim=1, bandwidth=0.1)
    trace.add(np.array([0.0]), 3, 2.0)
    assert trace.habit(np.array([0.1]))[3] == pytest.approx(2.0 * math.exp(-0.5))
    assert trace.habit(np.array([5.0]))[3] == pytest.approx(0.0, abs=1e-300)


def test_habit_vectorised_equals_loop_and_action_smoothing() -> None:
    rng = np.random.default_rng(1)
    for ab in (0.0, 0.2):
        trace = HabitTrace(context_dim=2, bandwidth=0.3, action_bandwidth=ab)
        for _ in range(30):
            trace.add(rng.random(2), int(rng.integers(0, N_ACTIONS)), float(rng.normal()))
        state = trace.state_dict()
        c = rng.random(2)
        w = np.exp(-0.5 * (((state["contexts"] - c) / 0.3) ** 2).sum(axis=1))
        ka = trace._ka
        loop = [
            max(
                0.0,
                sum(
                    ka[a, state["actions"][k]] * w[k] * state["increments"][k]
                    for k in range(len(w))
                ),
            )
            for a in range(N_ACTIONS)
        ]
        np.testing.assert_allclose(trace.habit(c), loop, atol=1e-12)
        other = HabitTrace(context_dim=2, action_bandwidth=ab)
        other.load_state_dict(state)
        np.testing.assert_array_equal(other.habit(c), trace.habit(c))


def test_habit_capacity_drops_oldest() -> None:
    trace = HabitTrace(context_dim=1, bandwidth=1.0, capacity=2)
    for a in (1, 2, 3):
        trace.add(np.zeros(1), a, 1.0)
    h = trace.habit(np.zeros(1))
    assert len(trace) == 2 and h[1] == 0.0 and h[2] == h[3] == 1.0


def test_act_sums_rule_types_and_breaks_ties_with_the_generator() -> None:
    a, b = np.zeros(N_ACTIONS), np.zeros(N_ACTIONS)
    a[10], b[10], b[20] = 1.0, 0.5, 1.2
    assert act([a, b], np.random.default_rng(0)) == 10
    tied = np.zeros(N_ACTIONS)
    tied[[3, 50, 99]] = 2.0
    picks = {act([tied], np.random.default_rng(s)) for s in range(40)}
    assert picks == {3, 50, 99}
    assert act([tied], np.random.default_rng(5)) == act([tied], np.random.default_rng(5))
    nan = np.full(N_ACTIONS, np.nan)
    nan[4] = -1.0
    assert act([nan], np.random.default_rng(0)) == 4

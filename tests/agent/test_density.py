"""Kernel memory: exact identities, generating-model ground truth, reference agreement."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from kde_reference import reference_stats

from cocreate_ma.agent.actions import N_ACTIONS, action_grid, action_index, action_kernel
from cocreate_ma.agent.density import KernelMemory, MemoryConfig

FIELDS = ("info", "entropy", "ess", "log_density")
#: The pooled variant as the agent uses it (a config's defaults are the joint variant's).
POOLED: dict[str, Any] = {"variant": "pooled", "density_action_bandwidth": 0.1, "pool_info": True}
#: The estimator alone: exact action match in the density too, nothing pooled.
EXACT: dict[str, Any] = {"variant": "pooled", "density_action_bandwidth": 0.0}
#: (name, config keywords, reference keywords) of the three action kernels.
VARIANTS = (
    ("exact", EXACT, {}),
    ("pooled", POOLED, {"pool_bandwidth": 0.1}),
    ("joint", {"action_bandwidth": 0.15}, {"action_bandwidth": 0.15}),
    # Far actions' shifts too far apart for the product axis by axis: the 125 x B one.
    ("joint_narrow", {"action_bandwidth": 0.03}, {"action_bandwidth": 0.03}),
)


def _fill(cfg: MemoryConfig, c: np.ndarray, a: np.ndarray, r: np.ndarray) -> KernelMemory:
    mem = KernelMemory(cfg)
    for i in range(len(a)):
        mem.add(c[i], int(a[i]), r[i])
    return mem


def _assert_stats_close(x: object, y: object, tol: float) -> None:
    for f in FIELDS:
        np.testing.assert_allclose(getattr(x, f), getattr(y, f), rtol=0, atol=tol, err_msg=f)


# ---------------------------------------------------------------- actions


def test_action_grid_index_roundtrip() -> None:
    grid = action_grid()
    assert grid.shape == (N_ACTIONS, 3)
    assert all(action_index(grid[i]) == i for i in range(N_ACTIONS))
    assert action_index(np.array([0.3, 0.9, 0.1])) == 1 * 25 + 4 * 5 + 0


def test_action_kernel_columns_sum_to_one() -> None:
    np.testing.assert_array_equal(action_kernel(0.0), np.eye(N_ACTIONS))
    k = action_kernel(0.1)
    np.testing.assert_allclose(k.sum(axis=0), 1.0)
    assert np.all(np.argmax(k, axis=0) == np.arange(N_ACTIONS))


# ---------------------------------------------------------------- reference


@pytest.mark.parametrize(("variant", "kw", "ref_kw"), VARIANTS, ids=[v[0] for v in VARIANTS])
@pytest.mark.parametrize("prior_weight", [1e-3, 1.0])
def test_fast_agrees_with_reference(
    variant: str, kw: dict[str, Any], ref_kw: dict[str, Any], prior_weight: float
) -> None:
    rng = np.random.default_rng(7)
    n = 30
    c, r = rng.random((n, 2)), rng.random((n, 2))
    a = rng.integers(0, 5, n)
    cfg = MemoryConfig(
        context_dim=2,
        response_dim=2,
        capacity=64,
        context_bandwidth=(0.3, 0.2),
        response_bandwidth=(0.15, 0.25),
        prior_weight=prior_weight,
        **kw,
    )
    mem = _fill(cfg, c, a, r)
    # Pooling needs every action's I; the others are spot-checked.
    only = list(range(N_ACTIONS)) if variant == "pooled" else [0, 1, 2, 3, 4, 5, 6, 30, 124]
    if variant == "joint_narrow":
        only = only[:-1]  # the reference's unshifted weights underflow at action 124
    for query in rng.random((2, 2)):
        got = mem.evaluate(query)
        ref = reference_stats(
            c,
            a,
            r,
            query,
            np.array([0.3, 0.2]),
            np.array([0.15, 0.25]),
            prior_weight=prior_weight,
            only=None if variant == "pooled" else only,
            **ref_kw,
        )
        for f in (*FIELDS, "log_count"):
            np.testing.assert_allclose(
                getattr(got, f)[only], ref[f][only], rtol=0, atol=1e-9, err_msg=f
            )


@pytest.mark.parametrize("kw", [EXACT, {"action_bandwidth": 0.1}], ids=["exact", "joint"])
def test_evaluate_action_equals_evaluate(kw: dict[str, Any]) -> None:
    # The pooled variant's evaluate_action is the exact-match one (own I).
    rng = np.random.default_rng(8)
    cfg = MemoryConfig(capacity=100, **kw)
    mem = _fill(cfg, rng.random((80, 6)), rng.integers(0, 10, 80), rng.random((80, 3)))
    query = rng.random(6)
    stats = mem.evaluate(query)
    for a in (0, 3, 9, 50):
        got = mem.evaluate_action(query, a)
        want = (stats.info[a], stats.entropy[a], stats.ess[a])
        np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-12)


def test_joint_evaluate_action_is_bitwise_evaluates_row() -> None:
    # Computed alone (no evaluate before it at that context) or read back
    # from the last evaluate: the same bits, also after the samples change.
    rng = np.random.default_rng(9)
    cfg = MemoryConfig(capacity=100)
    mem = _fill(cfg, rng.random((60, 6)), rng.integers(0, 10, 60), rng.random((60, 3)))
    query = rng.random(6)
    for step in range(3):
        alone = [mem.evaluate_action(query, a) for a in (0, 3, 9, 50, 124)]
        stats = mem.evaluate(query)
        for a, got in zip((0, 3, 9, 50, 124), alone, strict=True):
            want = (stats.info[a], stats.entropy[a], stats.ess[a])
            assert got == want == mem.evaluate_action(query, a)
        mem.add(query + 0.01 * step, 3, rng.random(3))


def test_surprise_matches_explicit_conditional() -> None:
    rng = np.random.default_rng(3)
    c, r, a = rng.random((30, 2)), rng.random((30, 1)), rng.integers(0, 2, 30)
    h_c, h_r, w0 = 0.2, 0.1, 1.0
    cfg = MemoryConfig(
        context_dim=2,
        response_dim=1,
        capacity=30,
        context_bandwidth=h_c,
        response_bandwidth=h_r,
        **POOLED,
    )
    mem = _fill(cfg, c, a, r)
    query, obs = np.array([0.4, 0.6]), np.array([0.3])
    wc = np.exp(-0.5 * (((c - query) / h_c) ** 2).sum(axis=1)) * (a == 1)
    kr = np.exp(-0.5 * ((r[:, 0] - obs[0]) / h_r) ** 2) / (math.sqrt(2 * math.pi) * h_r)
    expected = -math.log((np.sum(wc * kr) + w0 * 1.0) / (wc.sum() + w0))
    assert mem.surprise(query, 1, obs) == pytest.approx(expected, abs=1e-12)
    # No sample of action 7: the conditional is the prior alone.
    assert mem.surprise(query, 7, obs) == pytest.approx(0.0, abs=1e-12)


# ---------------------------------------------------------------- exact identities


@pytest.mark.parametrize("prior_weight", [1e-3, 1.0])
def test_uniform_weights_give_zero_information(prior_weight: float) -> None:
    rng = np.random.default_rng(0)
    n = 50
    cfg = MemoryConfig(
        context_dim=2, response_dim=2, capacity=n, prior_weight=prior_weight, **EXACT
    )
    mem = KernelMemory.from_samples(np.zeros((n, 2)), np.full(n, 4), rng.random((n, 2)), cfg)
    stats = mem.evaluate(np.zeros(2))
    assert stats.info[4] == pytest.approx(0.0, abs=1e-12)
    assert stats.ess[4] == pytest.approx(n)


# Small n: the box grows with n, and where the prior density is ~1e-9 of a
# kernel's peak, removing a response's own kernel loses ~1e-9 to rounding.
@pytest.mark.parametrize("n", [2, 3, 5])
def test_far_apart_single_samples_give_closed_form_information(n: int) -> None:
    # Each sample alone: at its own context the held-out conditional is the
    # prior alone, so I = π_k log((n - 1 + w0) / w0) + π_0 log((n + w0) / (1 + w0))
    # with π_k = 1 / (1 + w0) and π_0 = w0 / (1 + w0) (no kernel reaches the
    # prior's quadrature points either).
    contexts = np.arange(n)[:, None] * 40.0 * np.ones((1, 2))
    responses = np.arange(n)[:, None] * 100.0 * np.ones((1, 3))
    w0 = 1.0
    cfg = MemoryConfig(
        context_dim=2,
        response_dim=3,
        capacity=n,
        prior_weight=w0,
        response_low=-20.5,
        response_high=100.0 * (n - 1) + 70.5,
        context_bandwidth=1.0,
        response_bandwidth=1.0,
        **EXACT,
    )
    mem = KernelMemory.from_samples(contexts, np.zeros(n, int), responses, cfg)
    grid = -20.5 + (np.arange(3) + 0.5) / 3 * (100.0 * (n - 1) + 91.0)
    assert np.min(np.abs(grid[:, None] - responses[None, :, 0])) > 11.0
    truth = (math.log((n - 1 + w0) / w0) + w0 * math.log((n + w0) / (1 + w0))) / (1 + w0)
    for k in range(n):
        stats = mem.evaluate(contexts[k])
        # 1e-9: |x|² - 2x·y + |y|² at contexts hundreds of bandwidths apart.
        assert stats.info[0] == pytest.approx(truth, abs=1e-9)
        # The far-away samples underflow in float64 without log-domain weights.
        assert stats.ess[0] == pytest.approx(1.0)


def test_entropy_never_below_kernel_entropy() -> None:
    rng = np.random.default_rng(5)
    h_r = np.array([0.05, 0.1, 0.2])
    kernel_entropy = float(np.sum(0.5 * np.log(2 * np.pi * np.e * h_r**2)))
    for spread in (0.0, 0.01, 0.1, 1.0):
        cfg = MemoryConfig(
            context_dim=6,
            capacity=300,
            prior_weight=1e-3,
            context_bandwidth=0.3,
            response_bandwidth=tuple(h_r),
            **POOLED,
        )
        r = 0.5 + spread * rng.standard_normal((300, 3))
        mem = KernelMemory.from_samples(rng.random((300, 6)), rng.integers(0, 125, 300), r, cfg)
        h = mem.evaluate(rng.random(6)).entropy
        assert np.all(h[np.isfinite(h)] >= kernel_entropy - 1e-12)


def test_unexperienced_actions_get_prior_values() -> None:
    rng = np.random.default_rng(1)
    mem = KernelMemory.from_samples(
        rng.random((40, 6)),
        np.zeros(40, int),
        np.full((40, 3), 0.5),
        MemoryConfig(capacity=40, **EXACT),
    )
    stats = mem.evaluate(rng.random(6))
    # A broad conditional against a concentrated marginal: large I (open point 3).
    assert np.all(stats.info[1:] == stats.info[1])
    assert stats.info[1] > 2.0
    assert stats.entropy[1] == pytest.approx(0.0)  # log volume of the unit box
    assert np.all(stats.ess[1:] == 0.0) and np.all(np.isneginf(stats.log_density[1:]))
    empty = KernelMemory(MemoryConfig(capacity=10, **POOLED)).evaluate(np.zeros(6))
    assert np.all(empty.info == 0.0) and np.all(empty.entropy == 0.0)


def test_constant_responses_stay_finite() -> None:
    rng = np.random.default_rng(2)
    n = 200
    mem = KernelMemory.from_samples(
        rng.random((n, 6)),
        rng.integers(0, 3, n),
        np.full((n, 3), 0.3),
        MemoryConfig(capacity=n, **POOLED),
    )
    _, h_r = mem.bandwidths
    assert np.all(h_r == mem.config.bandwidth_floor)
    stats = mem.evaluate(rng.random(6))
    assert np.all(np.isfinite(stats.info)) and np.all(np.isfinite(stats.entropy))


# ---------------------------------------------------------------- generating models


# Leave-one-out needs a prior; a tiny one over a wide box barely touches the densities.
LOO: dict[str, Any] = {
    "prior_weight": 1e-3,
    "response_low": -8.0,
    "response_high": 8.0,
    **EXACT,
}


def _mean_info_1d(rho: float, n: int, seed: int, est: dict[str, Any]) -> float:
    rng = np.random.default_rng(seed)
    x = rng.standard_normal(n)
    y = rho * x + math.sqrt(1 - rho**2) * rng.standard_normal(n)
    cfg = MemoryConfig(
        context_dim=1,
        response_dim=1,
        capacity=n,
        bandwidth_scale=1.0,
        **est,  # type: ignore[arg-type]
    )
    mem = KernelMemory.from_samples(x[:, None], np.zeros(n, int), y[:, None], cfg)
    return float(np.mean([mem.evaluate(x[i : i + 1]).info[0] for i in range(0, n, 5)]))


@pytest.mark.parametrize("seed", [0, 1])
def test_bivariate_gaussian_mutual_information(seed: int) -> None:
    # MI of a bivariate normal with rho = 0.5 is -log(1 - rho^2) / 2 = 0.1438 nats.
    # Averaging I(c) over the sample's contexts estimates it; at N = 1000 with
    # Scott bandwidths the estimate is within 0.05 nats.
    truth = -0.5 * math.log(1 - 0.25)
    assert abs(_mean_info_1d(0.5, 1000, seed, LOO) - truth) < 0.05


def test_independent_response_information_near_zero() -> None:
    # Stated tolerance: at N = 1000, 1-D, the mean I of an independent response
    # is within 0.03 of 0 (leave-one-out's bias is slightly negative).
    assert abs(_mean_info_1d(0.0, 1000, 3, LOO)) < 0.03


def test_small_sample_bias_at_default_bandwidths() -> None:
    # 6-D contexts, 125 actions, independent responses, N = 1000, default (twice
    # Scott) bandwidths: ess per experienced action ~3. Measured mean I over the
    # experienced actions (seeds 0-2): -0.22 nats. Stated tolerance: within
    # 0.35 of 0 (scoring each response with its own kernel would give +0.66).
    rng = np.random.default_rng(0)
    n = 1000
    c, a, r = rng.random((n, 6)), rng.integers(0, 125, n), rng.random((n, 3))
    cfg = MemoryConfig(capacity=n, prior_weight=1e-3, **EXACT)
    mem = KernelMemory.from_samples(c, a, r, cfg)
    vals = []
    for q in c[:10]:
        stats = mem.evaluate(q)
        vals.extend(stats.info[np.exp(stats.log_count) >= 0.5])
    assert abs(float(np.mean(vals))) < 0.35


def test_deterministic_response_gives_large_information() -> None:
    rng = np.random.default_rng(4)
    n = 1000
    x = rng.uniform(0, 1, n)
    cfg = MemoryConfig(
        context_dim=1,
        response_dim=1,
        capacity=n,
        bandwidth_scale=1.0,
        **LOO,  # type: ignore[arg-type]
    )
    infos = []
    for y in (x, rng.permutation(x)):
        mem = KernelMemory.from_samples(x[:, None], np.zeros(n, int), y[:, None], cfg)
        infos.append(np.mean([mem.evaluate(x[i : i + 1]).info[0] for i in range(0, n, 10)]))
    # The true MI is infinite; the kernel estimate is bounded by its bandwidths.
    assert infos[0] > 1.0
    assert infos[0] > 20 * abs(infos[1])


def test_kl_between_gaussians() -> None:
    # Action 1's responses ~ N(1, 0.3^2), the rest ~ N(0, 1); contexts carry no
    # information (all zero), so I at action 1 is KL(p1 || marginal). Ground truth
    # is that KL of the smoothed generating densities (each variance + h^2),
    # integrated on a fine grid.
    rng = np.random.default_rng(6)
    n1, n0, h = 300, 2700, 0.1
    r = np.concatenate([1 + 0.3 * rng.standard_normal(n1), rng.standard_normal(n0)])
    a = np.concatenate([np.ones(n1, int), np.zeros(n0, int)])
    cfg = MemoryConfig(
        context_dim=1,
        response_dim=1,
        capacity=n1 + n0,
        context_bandwidth=1.0,
        response_bandwidth=h,
        **LOO,  # type: ignore[arg-type]
    )
    mem = KernelMemory.from_samples(np.zeros((n1 + n0, 1)), a, r[:, None], cfg)
    grid = np.linspace(-8, 8, 20001)

    def normal(m: float, s2: float) -> np.ndarray:
        out: np.ndarray = np.exp(-0.5 * (grid - m) ** 2 / s2) / np.sqrt(2 * np.pi * s2)
        return out

    p1 = normal(1.0, 0.09 + h**2)
    marg = 0.1 * p1 + 0.9 * normal(0.0, 1.0 + h**2)
    truth = float(np.sum(p1 * np.log(p1 / marg)) * (grid[1] - grid[0]))
    # One-sided: the estimate lies 0.01-0.08 nats above the truth at 300
    # samples (seeds 6-9), so allow 0.1 above it and only 0.03 below.
    assert truth - 0.03 < mem.evaluate(np.zeros(1)).info[1] < truth + 0.1


# ---------------------------------------------------------------- incremental state


def _random_samples(seed: int, n: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    return rng.random((n, 6)), rng.integers(0, 12, n), rng.random((n, 3))


FIXED: dict[str, Any] = {"capacity": 150, "context_bandwidth": 0.25, "response_bandwidth": 0.2}
FROZEN = MemoryConfig(**FIXED, **POOLED)
#: Keywords of both back-ends, the pooled one as the agent uses it.
BACKENDS = pytest.mark.parametrize(
    "variant", [POOLED, {"action_bandwidth": 0.2}], ids=["pooled", "joint"]
)


@BACKENDS
def test_incremental_add_equals_batch_rebuild(variant: dict[str, Any]) -> None:
    cfg = MemoryConfig(**FIXED, **variant)
    c, a, r = _random_samples(0, 120)
    inc = _fill(cfg, c, a, r)
    batch = KernelMemory.from_samples(c, a, r, cfg)
    query = np.random.default_rng(1).random(6)
    _assert_stats_close(inc.evaluate(query), batch.evaluate(query), 1e-10)
    inc.rebuild()
    _assert_stats_close(inc.evaluate(query), batch.evaluate(query), 1e-10)


@BACKENDS
def test_eviction_drops_oldest_first(variant: dict[str, Any]) -> None:
    cfg = MemoryConfig(**FIXED, **variant)
    c, a, r = _random_samples(2, 400)
    inc = _fill(cfg, c, a, r)
    assert len(inc) == cfg.capacity
    kept = KernelMemory.from_samples(c[-150:], a[-150:], r[-150:], cfg)
    np.testing.assert_array_equal(inc.samples()[0], c[-150:])
    query = np.random.default_rng(3).random(6)
    _assert_stats_close(inc.evaluate(query), kept.evaluate(query), 1e-9)


def test_automatic_bandwidths_refit_and_floor() -> None:
    c, a, r = _random_samples(4, 100)
    mem = _fill(MemoryConfig(capacity=100, **POOLED), c, a, r)
    h_c, h_r = mem.bandwidths
    factor = mem.samples()[0].shape[0] ** (-1 / 13)
    # Refits happen at N = 20, 30, 45, 68 with rebuild_growth = 1.5.
    np.testing.assert_allclose(h_c, 2.0 * c[:68].std(axis=0) * 68 ** (-1 / 13))
    assert np.all(h_r > 0) and factor > 0
    batch = KernelMemory.from_samples(c, a, r, MemoryConfig(capacity=100, **POOLED))
    np.testing.assert_allclose(batch.bandwidths[0], 2.0 * c.std(axis=0) * 100 ** (-1 / 13))


@BACKENDS
def test_state_dict_round_trip_is_exact(variant: dict[str, Any]) -> None:
    cfg = MemoryConfig(capacity=90, **variant)
    c, a, r = _random_samples(5, 200)
    mem = _fill(cfg, c, a, r)
    state = mem.state_dict()
    assert all(isinstance(v, np.ndarray) for v in state.values())
    loaded = KernelMemory.from_state_dict(state, cfg)
    again = loaded.state_dict()
    assert state.keys() == again.keys()
    for k in state:
        np.testing.assert_array_equal(state[k], again[k], err_msg=k)
    query = np.random.default_rng(6).random(6)
    x, y = mem.evaluate(query), loaded.evaluate(query)
    for f in FIELDS:
        np.testing.assert_array_equal(getattr(x, f), getattr(y, f), err_msg=f)
    # Both continue identically.
    for m in (mem, loaded):
        m.add(query, 3, np.full(3, 0.5))
    _assert_stats_close(mem.evaluate(query), loaded.evaluate(query), 0.0)
    with pytest.raises(ValueError, match="different MemoryConfig"):
        KernelMemory.from_state_dict(state, MemoryConfig(capacity=91, **variant))


@settings(max_examples=25, deadline=None)
@given(st.permutations(list(range(30))), st.integers(0, 2**31 - 1))
def test_memory_order_does_not_matter(perm: list[int], seed: int) -> None:
    c, a, r = _random_samples(seed, 30)
    idx = np.asarray(perm)
    one = KernelMemory.from_samples(c, a, r, FROZEN)
    two = _fill(FROZEN, c[idx], a[idx], r[idx])
    query = np.random.default_rng(seed + 1).random(6)
    _assert_stats_close(one.evaluate(query), two.evaluate(query), 1e-10)


def test_density_action_kernel_smooths_counts_only() -> None:
    # The density's kernel alone: p(c, a) equals the dense path's with the same
    # kernel, while I, H and ess stay those of exact matching.
    rng = np.random.default_rng(12)
    c, a, r = rng.random((150, 6)), rng.integers(0, 40, 150), rng.random((150, 3))
    base: dict[str, Any] = dict(capacity=200, pool_info=False)
    hybrid = _fill(MemoryConfig(**base, variant="pooled", density_action_bandwidth=0.1), c, a, r)
    exact = _fill(MemoryConfig(**base, **EXACT), c, a, r)
    dense = _fill(MemoryConfig(**base, action_bandwidth=0.1), c, a, r)
    query = rng.random(6)
    h, e, d = hybrid.evaluate(query), exact.evaluate(query), dense.evaluate(query)
    np.testing.assert_allclose(h.log_density, d.log_density, rtol=0, atol=1e-9)
    for f in ("info", "entropy", "ess"):
        np.testing.assert_array_equal(getattr(h, f), getattr(e, f), err_msg=f)
    # Untried actions next to tried ones get a finite count; far ones stay tiny.
    assert np.isfinite(h.log_count[45]) and not np.isfinite(e.log_count[45])
    assert h.log_count[45] > h.log_count[124]
    # A narrow kernel spans more than exp's range: the log-domain fallback.
    # Two far corners of the grid, one of them seen only in far-off contexts:
    # its count is more than exp's range below the other's.
    corner = np.where(a % 2 == 0, 0, 124)
    far_c = c + 8.0 * (corner == 124)[:, None]
    fixed = dict(base, context_bandwidth=0.3)
    narrow_cfg = MemoryConfig(**fixed, variant="pooled", density_action_bandwidth=0.02)
    narrow = _fill(narrow_cfg, far_c, corner, r)
    narrow_dense = _fill(MemoryConfig(**fixed, action_bandwidth=0.02), far_c, corner, r)
    got, want = narrow.evaluate(query).log_count, narrow_dense.evaluate(query).log_count
    finite = np.isfinite(want)
    assert want[0] - want[124] > 800
    np.testing.assert_allclose(got[finite], want[finite], rtol=1e-9, atol=1e-9)
    assert not np.any(np.isfinite(got[~finite]))


def test_pooled_information_averages_neighbours_by_mass() -> None:
    rng = np.random.default_rng(13)
    c, a, r = rng.random((150, 6)), rng.integers(0, 40, 150), rng.random((150, 3))
    plain = _fill(MemoryConfig(capacity=200, **{**POOLED, "pool_info": False}), c, a, r)
    pooled = _fill(MemoryConfig(capacity=200, **POOLED), c, a, r)
    query = rng.random(6)
    p, q = plain.evaluate(query), pooled.evaluate(query)
    exact = _fill(MemoryConfig(capacity=200, **EXACT), c, a, r).evaluate(query)
    weights = action_kernel(0.1) * (np.exp(exact.log_count) + 1.0)[None, :]
    want = (weights @ exact.info) / weights.sum(axis=1)
    np.testing.assert_allclose(q.info, want, rtol=1e-12, atol=1e-12)
    assert not np.allclose(q.info, p.info)
    for f in ("entropy", "ess", "log_count"):  # only I is pooled
        np.testing.assert_array_equal(getattr(q, f), getattr(p, f), err_msg=f)


def test_config_validation() -> None:
    # The variant is named; the defaults are the joint variant's, the agent's.
    assert MemoryConfig() == MemoryConfig(variant="joint", capacity=5000, action_bandwidth=0.1)
    joint = MemoryConfig(capacity=100)
    assert (joint.density_action_bandwidth, joint.pool_info) == (None, False)
    assert type(KernelMemory(joint)).__name__ == "JointMemory"
    assert type(KernelMemory()).__name__ == "JointMemory"
    pooled = MemoryConfig(variant="pooled", capacity=100)
    assert type(KernelMemory(pooled)).__name__ == "PooledMemory"
    # Each variant's own settings do not apply to the other.
    for key, value in (("density_action_bandwidth", 0.3), ("pool_info", True)):
        with pytest.raises(ValueError, match=f"{key} belongs to the pooled variant"):
            MemoryConfig(capacity=100, **{key: value})
    assert pooled.action_bandwidth == 0.0  # no action kernel in its conditional
    assert pooled == MemoryConfig(variant="pooled", capacity=100, action_bandwidth=0.0)
    with pytest.raises(ValueError, match="belongs to the joint variant"):
        MemoryConfig(variant="pooled", action_bandwidth=0.3)
    with pytest.raises(ValueError, match="needs action_bandwidth > 0"):
        MemoryConfig(action_bandwidth=0.0)
    with pytest.raises(ValueError, match="variant must be one of"):
        MemoryConfig(variant="dense")
    with pytest.raises(ValueError, match="needs a config of the joint variant"):
        type(KernelMemory(joint))(pooled)
    with pytest.raises(ValueError, match="density_action_bandwidth must be"):
        MemoryConfig(density_action_bandwidth=-1.0)
    with pytest.raises(ValueError, match="capacity"):
        MemoryConfig(capacity=10_000)
    with pytest.raises(ValueError, match="prior_weight must be"):
        MemoryConfig(prior_weight=0.0)
    with pytest.raises(ValueError, match="response_high"):
        MemoryConfig(response_low=1.0, response_high=0.0)
    with pytest.raises(ValueError, match="action must be"):
        KernelMemory().add(np.zeros(6), 125, np.zeros(3))


def test_joint_memory_pickles_its_written_gram_only() -> None:
    import pickle

    rng = np.random.default_rng(10)
    mem = _fill(MemoryConfig(), rng.random((50, 6)), rng.integers(0, 9, 50), rng.random((50, 3)))
    blob = pickle.dumps(mem)
    assert len(blob) < 5_000_000  # not the 200 MB of a full-capacity Gram
    copy = pickle.loads(blob)
    query = rng.random(6)
    for f in FIELDS:
        np.testing.assert_array_equal(
            getattr(copy.evaluate(query), f), getattr(mem.evaluate(query), f)
        )
    response = rng.random(3)
    copy.add(query, 3, response)
    mem.add(query, 3, response)
    np.testing.assert_array_equal(copy.evaluate(query).info, mem.evaluate(query).info)

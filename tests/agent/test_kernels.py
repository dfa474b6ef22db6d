"""The agent's fixed-order kernels: accurate, and summed in the order they promise."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from cocreate_ma.agent import kernels as fx

RNG = np.random.default_rng(20261221)


def _ulps(got: np.ndarray, x: np.ndarray, fn: str) -> float:
    """Largest error of ``got`` in units of the last place, against long double."""
    ref = getattr(np, fn)(x.astype(np.longdouble))
    spacing = np.spacing(np.abs(ref.astype(np.float64))).astype(np.longdouble)
    return float(np.max(np.abs((got.astype(np.longdouble) - ref) / spacing)))


def test_exp_within_one_ulp_over_its_range() -> None:
    x = np.concatenate(
        [
            RNG.uniform(-708.3, 709.7, 400_000),
            RNG.uniform(-1.0, 1.0, 100_000),
            RNG.uniform(-1e-9, 1e-9, 1_000),
            np.array([0.0, -0.0, 1.0, -1.0, 709.7, -708.3]),
        ]
    )
    assert _ulps(fx.exp(x), x, "exp") < 1.0


def test_exp_edges() -> None:
    x = np.array([np.nan, np.inf, -np.inf, 709.79, -745.2, -745.1, -720.0])
    got = fx.exp(x)
    assert np.isnan(got[0])
    assert got[1] == np.inf and got[2] == 0.0 and got[3] == np.inf and got[4] == 0.0
    # Subnormal results: within one subnormal step of the exact value.
    exact = np.exp(x[5:].astype(np.longdouble)).astype(np.float64)
    assert np.all(np.abs(got[5:] - exact) <= 5e-324)


def test_log_within_one_ulp_over_its_range() -> None:
    x = np.concatenate(
        [
            np.exp(RNG.uniform(-700.0, 700.0, 400_000)),
            RNG.uniform(0.5, 2.0, 100_000),
            1.0 + RNG.uniform(-1e-7, 1e-7, 1_000),
            np.array([1.0, 2.0, math.sqrt(2.0), 5e-324, 1e-310, 2.2250738585072014e-308]),
        ]
    )
    assert _ulps(fx.log(x), x, "log") < 1.0


def test_log_edges() -> None:
    got = fx.log(np.array([np.nan, np.inf, -1.0, 0.0, -0.0, 1.0]))
    assert np.isnan(got[0]) and got[1] == np.inf and np.isnan(got[2])
    assert got[3] == -np.inf and got[4] == -np.inf and got[5] == 0.0


def test_scalars_are_floats_and_equal_the_array_form() -> None:
    for value in (0.3, 1.0, 12.5, -3.25):
        assert isinstance(fx.exp(value), float)
        assert fx.exp(value) == fx.exp(np.array([value]))[0]
    for value in (0.3, 1.0, 12.5):
        assert isinstance(fx.log(value), float)
        assert fx.log(value) == fx.log(np.array([value]))[0]
    assert fx.exp(np.float64(2.0)) == fx.exp(2.0)
    shaped = RNG.uniform(0.1, 3.0, (3, 4, 5))
    assert fx.log(shaped).shape == shaped.shape
    assert fx.log(shaped[:, ::2]).tolist() == fx.log(shaped[:, ::2].copy()).tolist()


def test_derived_functions_against_numpy() -> None:
    a, b = RNG.normal(0, 30, 10_000), RNG.normal(0, 30, 10_000)
    assert np.max(np.abs(fx.logaddexp(a, b) - np.logaddexp(a, b))) < 1e-13
    edge = fx.logaddexp(
        np.array([-np.inf, np.inf, 3.0, -np.inf]), np.array([-np.inf, np.inf, 3.0, 2.0])
    )
    assert edge.tolist() == [-np.inf, np.inf, 3.0 + math.log(2.0), 2.0]
    small = RNG.normal(0, 1e-10, 1000)
    assert np.max(np.abs(fx.log1p(small) / np.log1p(small) - 1.0)) < 1e-15
    t = RNG.normal(0, 3, 10_000)
    assert np.max(np.abs(fx.tanh(t) - np.tanh(t))) < 1e-15
    assert fx.tanh(1e-20) == 1e-20 and fx.tanh(0.0) == 0.0
    v = RNG.normal(0, 20, (7, 40))
    assert np.max(np.abs(fx.logsumexp(v, axis=1) - np.logaddexp.reduce(v, axis=1))) < 1e-12
    assert fx.logsumexp(np.full(3, -np.inf)) == -np.inf
    assert abs(fx.power(4000.0, -0.1) - 4000.0**-0.1) < 1e-15


def _sequential_matmul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    out = np.zeros((a.shape[0], b.shape[1]))
    for i in range(a.shape[0]):
        for j in range(b.shape[1]):
            s = 0.0
            for p in range(a.shape[1]):
                s += float(a[i, p]) * float(b[p, j])
            out[i, j] = s
    return out


@settings(max_examples=25, deadline=None)
@given(m=st.integers(1, 9), k=st.integers(1, 19), n=st.integers(1, 300), seed=st.integers(0, 2**16))
def test_matmul_sums_in_order(m: int, k: int, n: int, seed: int) -> None:
    rng = np.random.default_rng(seed)
    a, b = rng.normal(size=(m, k)), rng.normal(size=(k, n)) * 10.0 ** rng.integers(-8, 8, (k, 1))
    assert np.array_equal(fx.matmul(a, b), _sequential_matmul(a, b))
    assert np.array_equal(fx.matvec(a, b[:, 0]), _sequential_matmul(a, b[:, :1])[:, 0])


def test_products_against_numpy_and_their_errors() -> None:
    a, b = RNG.normal(size=(125, 117)), RNG.normal(size=(117, 1003))
    assert np.max(np.abs(fx.matmul(a, b) - a @ b)) < 1e-12
    assert np.max(np.abs(fx.matmul(a, b[:, 5]) - a @ b[:, 5])) < 1e-12
    stack, x = RNG.normal(size=(4, 6, 5)), RNG.normal(size=(4, 5, 1))
    assert np.max(np.abs(fx.batched_matvec(stack, x) - np.matmul(stack, x)[:, :, 0])) < 1e-13
    n = 40
    g = RNG.normal(size=(n, n))
    g = g + g.T
    rows, cols = np.tril_indices(n)
    v = RNG.normal(size=n)
    assert np.max(np.abs(fx.packed_symv(n, g[rows, cols], v) - g @ v)) < 1e-12
    with pytest.raises(ValueError, match="do not align"):
        fx.matmul(a, b[:5])
    with pytest.raises(ValueError, match="do not align"):
        fx.matvec(a, b[:5, 0])


def test_weighted_row_sums_in_entry_order() -> None:
    g = RNG.normal(size=(30, 17))
    rows = RNG.integers(0, 4, 50)
    src = RNG.integers(0, 30, 50)
    w = RNG.uniform(size=50)
    want = np.zeros((5, 17))
    for r, s, c in zip(rows, src, w, strict=True):
        want[r] = want[r] + c * g[s]
    got = fx.weighted_row_sums(rows, src, w, g, 5)
    assert np.array_equal(got, want)
    assert not got[4].any()
    # Rows of a transposed view, as the prior-point Gram is passed.
    assert np.array_equal(fx.weighted_row_sums(rows, src, w, g.T.copy().T, 5), want)


def test_symv_sums_rows_in_order() -> None:
    g = RNG.normal(size=(203, 203))
    g = g + g.T
    x = RNG.normal(size=203)
    want = np.zeros(203)
    for p in range(203):
        want = want + x[p] * g[p]
    assert np.array_equal(fx.symv(g, x), want)
    assert np.max(np.abs(fx.symv(g, x) - g @ x)) < 1e-12
    with pytest.raises(ValueError, match="do not align"):
        fx.symv(g[:5], x)


def test_loo_row_sums_element_by_element_and_in_order() -> None:
    r, b, n = 7, 11, 301
    q = RNG.uniform(0.0, 3.0, (r, n))
    q[2, 5] = np.inf  # the scalar form's row
    scale, pi0 = RNG.uniform(0.1, 1.0, r), RNG.uniform(0.0, 0.5, r)
    a_mat, cols = RNG.uniform(size=(r, b)), RNG.integers(0, b, n)
    w, u_at, log_marg = RNG.uniform(size=n), RNG.uniform(0.0, 2.0, n), RNG.normal(size=n)
    w[:3] = 0.0
    ck = 0.37
    s_q, s_m = fx.loo_row_sums(q, scale, a_mat, cols, w, pi0, u_at, log_marg, ck)
    for k in range(r):
        pi = (scale[k] * a_mat[k, cols]) * w
        v = ((scale[k] * q[k]) * ck + pi0[k] * u_at - ck * pi) / np.maximum(1.0 - pi, 1e-300)
        lq = fx.log(np.maximum(v, 1e-300))
        want_q = want_m = 0.0
        for i in range(n):
            want_q += float(pi[i] * lq[i])
            want_m += float(pi[i] * log_marg[i])
        assert s_q[k] == want_q and s_m[k] == want_m
    assert s_q[2] == np.inf


def test_grid_product_passes_axis_by_axis_in_order() -> None:
    n = 300
    x = RNG.normal(size=(125, n)) * 10.0 ** RNG.integers(-6, 6, (125, 1))
    coefs = [RNG.uniform(size=(125, 5)) for _ in range(3)]
    want = x
    for coef, stride in zip(coefs, (1, 5, 25), strict=True):
        nxt = np.empty_like(want)
        for r in range(125):
            base = r - ((r // stride) % 5) * stride
            v = coef[r, 0] * want[base]
            for d in range(1, 5):
                v = v + coef[r, d] * want[base + d * stride]
            nxt[r] = v
        want = nxt
    assert np.array_equal(fx.grid_product(*coefs, x), want)
    # The axis kernel's product is the action kernel (up to rounding).
    from cocreate_ma.agent.actions import action_kernel, axis_kernel

    k1, k = axis_kernel(0.1), action_kernel(0.1)
    full = np.einsum("ad,be,cf->abcdef", k1, k1, k1).reshape(125, 125)
    assert np.max(np.abs(full / k - 1.0)) < 1e-13  # exp of up to -48: relative 48 eps
    ones = np.ones((125, 5))
    got = fx.grid_product(
        k1[np.arange(125) % 5], k1[(np.arange(125) // 5) % 5], k1[np.arange(125) // 25] * ones, x
    )
    assert np.max(np.abs(got - k @ x)) < 1e-12 * np.max(np.abs(x))


def test_tiled_block_sums_are_the_full_matrix_rows_summed_in_order() -> None:
    n = 3 * fx.TILE + 17
    g = RNG.normal(size=(n, n))
    g = g + g.T
    tiles = np.zeros((fx.n_tiles(n + 40), fx.TILE, fx.TILE))
    fx.tiled_set_lines(tiles, np.arange(n), g)
    assert np.array_equal(fx.tiled_to_dense(tiles, n), g)
    labels, w = RNG.integers(0, 6, n), RNG.uniform(size=n)
    labels[::7], w[::7] = 6, 0.0  # left out: the scratch row
    want = np.zeros((6, n))
    for j in range(n):
        if labels[j] < 6:
            want[labels[j]] = want[labels[j]] + w[j] * g[j]
    assert np.array_equal(fx.tiled_block_sums(tiles, labels, w, 6)[:, :n], want)
    # One line set again (a sample replaced): row and column together.
    line = RNG.normal(size=n)
    fx.tiled_set_lines(tiles, np.array([5]), line[None, :])
    g[5, :], g[:, 5] = line, line
    assert np.array_equal(fx.tiled_to_dense(tiles, n), g)

"""Per-action blocks: bucketed and packed Gram matrices give the same products."""

from __future__ import annotations

import numpy as np

from cocreate_ma.agent.density import KernelMemory, MemoryConfig
from cocreate_ma.agent.memory.blocks import PACK_MIN, BlockStore, gram_rows


def _store(n: int, seed: int = 0) -> tuple[BlockStore, np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    zr, zp = rng.normal(size=(n + 1, 3)), rng.normal(size=(27, 3))
    store = BlockStore(n, 27)
    for slot in range(n):
        store.append(int(slot % 2), slot, zr, zp)
    return store, zr, zp


def _check_products(store: BlockStore, zr: np.ndarray, zp: np.ndarray, action: int) -> None:
    members = store.members(action)
    z = zr[members]
    pi = np.random.default_rng(len(members)).random(len(members))
    q, qp = store.block_products(action, pi)
    np.testing.assert_allclose(q, gram_rows(z, z) @ pi, rtol=1e-13, atol=0)
    np.testing.assert_allclose(qp, gram_rows(z, zp) @ pi, rtol=1e-13, atol=0)


def test_blocks_pack_at_the_threshold_and_unpack_below_it() -> None:
    n = 2 * PACK_MIN + 20
    store, zr, zp = _store(n)
    assert int(store.n[0]) >= PACK_MIN and 0 in store._packed
    _check_products(store, zr, zp, 0)
    # Remove from the middle and the end until the block is a bucket again.
    rng = np.random.default_rng(1)
    while store.n[0] >= PACK_MIN - 3:
        members = store.members(0)
        store.remove(0, int(members[rng.integers(0, len(members))]))
        _check_products(store, zr, zp, 0)
    assert 0 not in store._packed
    # The flat layout's products agree with the per-block ones.
    layout = store.layout()
    pi = rng.random(len(layout.idx))
    q, qp = BlockStore.apply_gram(layout, pi)
    for row, action in enumerate(layout.actions):
        lo = layout.starts[row]
        k = int(store.n[action])
        want_q, want_qp = store.block_products(int(action), pi[lo : lo + k])
        np.testing.assert_allclose(q[lo : lo + k], want_q, rtol=1e-13)
        np.testing.assert_allclose(qp[row], want_qp, rtol=1e-13)


def test_memory_with_packed_blocks_is_incremental_and_reloads_exactly() -> None:
    # Three actions, evictions carrying blocks up through the threshold and down.
    rng = np.random.default_rng(2)
    cap = 3 * PACK_MIN + 30
    pooled = {"variant": "pooled", "density_action_bandwidth": 0.1, "pool_info": True}
    cfg = MemoryConfig(capacity=cap, context_bandwidth=0.3, response_bandwidth=0.2, **pooled)
    n = 2 * cap
    c, r = rng.random((n, 6)), rng.random((n, 3))
    a = np.where(np.arange(n) < cap, rng.integers(0, 2, n), rng.integers(1, 4, n))
    mem = KernelMemory(cfg)
    for i in range(n):
        mem.add(c[i], int(a[i]), r[i])
    assert len(mem._blocks._packed) >= 2  # type: ignore[attr-defined]
    batch = KernelMemory.from_samples(c[-cap:], a[-cap:], r[-cap:], cfg)
    query = rng.random(6)
    x, y = mem.evaluate(query), batch.evaluate(query)
    for f in ("info", "entropy", "ess", "log_count"):
        np.testing.assert_allclose(getattr(x, f), getattr(y, f), rtol=0, atol=1e-10, err_msg=f)
    loaded = KernelMemory.from_state_dict(mem.state_dict(), cfg)
    for m in (mem, loaded):
        m.add(query, 2, np.full(3, 0.5))
    x, y = mem.evaluate(query), loaded.evaluate(query)
    for f in ("info", "entropy", "ess", "log_count"):
        np.testing.assert_array_equal(getattr(x, f), getattr(y, f), err_msg=f)
    for action in (1, 2, 3):
        assert mem.evaluate_action(query, action) == loaded.evaluate_action(query, action)

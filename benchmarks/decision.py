"""Time one decision of the agent's memories against naive scipy KDEs.

Two memory variants are timed on the same samples (see
:data:`cocreate_ma.agent.memory.config.MEMORY_VARIANTS`): the agent's default,
named in ``agent_default`` (today the joint variant, whose action kernel of 0.1
sits in the conditional as in p(c, a); at most 5 000 samples), and the pooled
variant (``MEMORY_VARIANTS["pooled"]``: exact action match in the conditional,
the same action kernel on p(c, a) only and I pooled under it; prior weight 1,
leave-one-out I, twice Scott's bandwidths; capacity raised to N where N
exceeds it). For each memory size N: two kernel memories (partner and ball
rule types), each with N random samples (context dim 6, response dim 3,
actions uniform over the 125), and a habit trace of N increments per memory.

* ``decision_ms``: one *decision* with the agent's default memories, for
  both memories I, trust, ruled, habit and motiv of all 125 actions, then the
  argmax (median wall time, one thread); None where N exceeds the default's
  ``capacity``. ``growth_exponent``: its local exponent k of ``ms ∝ N^k``
  from the previous N of the same run.
* ``floor_ms``: the memory floor of that decision: for each of the two rule
  types, the median wall time of numpy's ``G @ v`` over one float64 N x N
  matrix (one read of a response Gram), timed in the same run, summed;
  ``ratio_to_floor = decision_ms / floor_ms``.
* ``max_abs_diff``: the largest |ΔI| over the 125 actions of both default
  memories against :func:`dense_info`, a plain dense numpy evaluation of the
  same sums (the Gram built anew from the responses, full matrix products,
  no packing, blocking or caching).
* ``pooled_decision_ms``: the same decision with the pooled variant (median
  wall time over 80 contexts); ``pooled_decision_cpu_ms`` the median process
  CPU time of the same calls (on a shared machine, wall time also counts the
  time the process waits for a core); ``pooled_growth_exponent`` its k.
* ``update_ms``: adding one sample to one pooled memory; ``observe_ms``: what
  the agent does per observation of one rule type: the surprise and
  ``evaluate_action`` of the observed action, then the add (medians of 30).
* ``naive_ms``: the pooled variant's I computed with
  ``scipy.stats.gaussian_kde`` (one KDE per action for p(c, a) and p(c, a, r),
  one for p(r), each rebuilt per action; our bandwidths, set by evaluating the
  KDEs on whitened data with identity kernel covariance; the leave-one-out
  removal of each response's own kernel written out; pooled under the action
  kernel) on the identical samples, for 2 x 125 actions. Above
  ``NAIVE_FULL_MAX`` samples it runs on every 25th action of one memory (each
  action's own I, before pooling, which needs all 125) and is scaled to 2 x 125
  actions (``naive_extrapolated``).
* ``speedup_vs_naive = naive_ms / pooled_decision_ms``;
  ``pooled_max_abs_diff``: the largest |ΔI| between the pooled memory and the
  naive KDEs over what was compared (``compared``). The joint variant is also
  checked against the reference estimator in ``tests/agent/test_density.py``.

The agent's products are its own single-threaded kernels
(:mod:`cocreate_ma.agent.kernels`, no BLAS); scipy's reference runs on one
BLAS thread (``threadpoolctl``). Run:
``python benchmarks/decision.py [N ...]`` (one JSON line per N).
"""

from __future__ import annotations

import dataclasses
import json
import math
import sys
import time

import numpy as np
from scipy.stats import gaussian_kde
from threadpoolctl import threadpool_limits

from cocreate_ma.agent.actions import N_ACTIONS, action_kernel
from cocreate_ma.agent.config import AgentConfig
from cocreate_ma.agent.density import KernelMemory
from cocreate_ma.agent.indices import HabitTrace, act, motiv, ruled, trust
from cocreate_ma.agent.memory.config import MEMORY_VARIANTS

SIZES = (1000, 2000, 4000, 5000, 10_000, 20_000)
NAIVE_FULL_MAX = 5000
BETA = 0.5
D_C, D_R = 6, 3


def _identity_kde(points: np.ndarray) -> object:
    """A gaussian_kde over ``points`` (d, n) with identity kernel covariance.

    gaussian_kde ties its kernel to the data covariance and refuses n <= d, so it
    is built on a full-rank dummy set and then given our data and kernel.
    """
    d, n = points.shape
    kde = gaussian_kde(np.random.default_rng(0).standard_normal((d, d + 2)))
    kde.dataset, kde.n = points, n
    kde._weights, kde._neff = np.full(n, 1.0 / n), float(n)
    kde.covariance, kde.cho_cov = np.eye(d), np.eye(d)
    kde.log_det = d * math.log(2.0 * math.pi)
    return kde


def naive_info(
    mem: KernelMemory, context: np.ndarray, actions: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Each action's own I(c, a; R) and log count from scipy KDEs, recomputed per action."""
    c, a, r = mem.samples()
    h_c, h_r = mem.bandwidths
    w0 = mem.config.prior_weight
    n = len(a)
    zc, zr, z = c / h_c, r / h_r, context / h_c
    m = mem.config.prior_points_per_dim
    axis = (np.arange(m) + 0.5) / m
    prior = np.stack([g.ravel() for g in np.meshgrid(*([axis] * D_R), indexing="ij")], axis=1)
    log_hr, log_2pi_c = float(np.log(h_r).sum()), 0.5 * D_C * math.log(2 * math.pi)
    out = np.zeros(len(actions))
    counts = np.full(len(actions), -np.inf)
    for k, action in enumerate(actions):
        kde_r = _identity_kde(zr.T)  # naive: rebuilt per action
        sel = a == action
        evals = np.vstack([zr[sel], prior / h_r])
        inside = np.all((evals * h_r >= 0) & (evals * h_r <= 1), axis=1)
        log_prior = np.where(inside, math.log(w0) if w0 > 0 else -np.inf, -np.inf)
        n_a = int(sel.sum())
        own_k = np.zeros(len(evals))
        # Leave-one-out: remove each stored response's own kernel.
        own_k[:n_a] = math.exp(-0.5 * D_R * math.log(2 * math.pi) - log_hr)
        kde_marg = np.exp(math.log(n) + kde_r.logpdf(evals.T) - log_hr)  # type: ignore[attr-defined]
        log_marg = np.log(np.exp(log_prior) + kde_marg - own_k)
        log_marg[:n_a] -= math.log(n - 1 + w0)
        log_marg[n_a:] -= math.log(n + w0)
        if n_a == 0:
            out[k] = float(np.mean(-log_marg))
            continue
        kde_c = _identity_kde(zc[sel].T)
        kde_joint = _identity_kde(np.hstack([zc[sel], zr[sel]]).T)
        log_count = math.log(n_a) + float(kde_c.logpdf(z[:, None])[0]) + log_2pi_c  # type: ignore[attr-defined]
        counts[k] = log_count
        log_z = float(np.logaddexp(log_count, math.log(w0)))
        joint_pts = np.hstack([np.tile(z, (len(evals), 1)), evals]).T
        log_cond = math.log(n_a) + log_2pi_c + kde_joint.logpdf(joint_pts) - log_hr  # type: ignore[attr-defined]
        w_raw = np.exp(-0.5 * ((zc[sel] - z) ** 2).sum(axis=1))
        own_w = np.concatenate([w_raw, np.zeros(len(prior))])
        log_cond = np.log(np.exp(log_cond) - own_w * own_k + np.exp(log_prior))
        log_cond -= np.log(np.exp(log_z) - own_w)
        w = w_raw / math.exp(log_z)
        ratio = log_cond - log_marg
        pi0 = math.exp(math.log(w0) - log_z)
        out[k] = float(w @ ratio[:n_a]) + pi0 * float(ratio[n_a:].mean())
    return out, counts


def naive_pooled(mem: KernelMemory, context: np.ndarray) -> np.ndarray:
    """The pooled variant's I of all 125 actions: :func:`naive_info` averaged under the kernel."""
    info, log_count = naive_info(mem, context, np.arange(N_ACTIONS))
    bandwidth = mem.config.density_action_bandwidth
    kernel = action_kernel(bandwidth)
    weights = kernel * (np.exp(log_count) + mem.config.prior_weight)[None, :]
    pooled: np.ndarray = (weights @ info) / weights.sum(axis=1)
    return pooled


def dense_info(mem: KernelMemory, context: np.ndarray) -> np.ndarray:
    """The joint memory's I of all 125 actions, every sum written out in dense numpy.

    Reads the memory's samples (whitened), not its cached sums: the response
    Gram, the prior-point Gram, the leave-one-out marginal, the action-kernel
    weights and the Gram products are all computed here anew.
    """
    w0, ck, tiny = mem.config.prior_weight, mem._ck, 1e-300
    valid = np.flatnonzero(mem._valid[: mem._hi])
    zc, zr, acts = mem._zc[valid], mem._zr[valid], mem._a[valid]
    u_at, n = mem._u_at[valid], len(valid)
    z = (np.asarray(context, dtype=float) - mem._c0) / mem._h_c
    ev = -0.5 * ((zc - z) ** 2).sum(axis=1)
    sq = (zr * zr).sum(axis=1)
    gram = np.exp(-0.5 * np.maximum(sq[:, None] + sq[None, :] - 2.0 * zr @ zr.T, 0.0))
    zp = mem._zp
    pgram = np.exp(-0.5 * ((zp[:, None, :] - zr[None, :, :]) ** 2).sum(axis=2))
    log_marg = np.log(np.maximum(ck * (gram.sum(axis=1) - 1.0) + w0 * u_at, tiny))
    log_marg -= np.log(n - 1 + w0)
    log_pmarg = np.log(ck * pgram.sum(axis=1) + w0 * mem._u_box) - np.log(n + w0)
    with np.errstate(divide="ignore"):
        log_ka = np.log(action_kernel(mem.config.action_bandwidth))
    lw = log_ka[:, acts] + ev[None, :]
    m = lw.max(axis=1)
    u = np.exp(lw - m[:, None])
    log_count = m + np.log(u.sum(axis=1))
    log_z = np.logaddexp(log_count, np.log(w0))
    pi0 = np.exp(np.log(w0) - log_z)
    pi = u * np.exp(m - log_z)[:, None]
    q = ck * (pi @ gram) + pi0[:, None] * u_at[None, :]
    q = (q - ck * pi) / np.maximum(1.0 - pi, tiny)
    info = (pi * np.log(np.maximum(q, tiny))).sum(axis=1) - (pi * log_marg[None, :]).sum(axis=1)
    qp = ck * (pi @ pgram.T) + pi0[:, None] * mem._u_box
    info += pi0 * (np.log(qp).mean(axis=1) - log_pmarg.mean())
    out: np.ndarray = info
    return out


def floor_ms(n: int, reps: int = 15, seed: int = 0) -> float:
    """Median ms of numpy's ``G @ v`` over one float64 n x n matrix (one thread)."""
    rng = np.random.default_rng(seed)
    g, v = rng.random((n, n)), rng.random(n)
    g @ v  # first touch of the pages, outside the clock
    wall, _ = _times_ms(lambda: g @ v, reps)
    return wall


def _decide(
    mems: list[KernelMemory], traces: list[HabitTrace], c: np.ndarray, rng: np.random.Generator
) -> int:
    motivs = []
    for mem, trace in zip(mems, traces, strict=True):
        stats = mem.evaluate(c)
        tr = trust(stats.log_count, stats.n_total, BETA)
        motivs.append(motiv(ruled(stats.info, tr), trace.habit(c)))
    return act(motivs, rng)


def _times_ms(fn: object, reps: int) -> tuple[float, float]:
    """Median wall and median process CPU time of ``fn()`` over ``reps`` calls, in ms."""
    wall, cpu = [], []
    for _ in range(reps):
        t0, c0 = time.perf_counter(), time.process_time()
        fn()  # type: ignore[operator]
        wall.append(time.perf_counter() - t0)
        cpu.append(time.process_time() - c0)
    return 1e3 * float(np.median(wall)), 1e3 * float(np.median(cpu))


def run(n: int, seed: int = 0) -> dict[str, object]:
    """Measure one memory size ``n``; return the JSON row."""
    rng = np.random.default_rng(seed)
    pooled = MEMORY_VARIANTS["pooled"]
    cfg = dataclasses.replace(pooled, capacity=max(pooled.capacity, n + 60))
    mems, traces, data = [], [], []
    for _ in range(2):
        c, a, r = rng.random((n, D_C)), rng.integers(0, N_ACTIONS, n), rng.random((n, D_R))
        data.append((c, a, r))
        mems.append(KernelMemory.from_samples(c, a, r, cfg))
        trace = HabitTrace(D_C, bandwidth=mems[-1].bandwidths[0], capacity=n)
        trace.load_state_dict(
            {
                "contexts": c,
                "actions": a,
                "increments": rng.exponential(0.5, n),
                "bandwidth": mems[-1].bandwidths[0],
            }
        )
        traces.append(trace)
    contexts = rng.random((80, D_C))
    it = iter(np.tile(contexts, (100, 1)))
    _decide(mems, traces, contexts[0], rng)
    decision_ms, decision_cpu = _times_ms(lambda: _decide(mems, traces, next(it), rng), 80)

    # Measured on copies, so the decisions above and the comparison below see
    # the same samples.
    spare = KernelMemory.from_samples(*data[0], cfg)
    new = list(
        zip(
            rng.random((60, D_C)),
            rng.integers(0, N_ACTIONS, 60),
            rng.random((60, D_R)),
            strict=True,
        )
    )
    adds = iter(new[:30])
    update_ms, _ = _times_ms(lambda: spare.add(*next(adds)), 30)
    observations = iter(new[30:])

    def observe() -> None:
        c, a, r = next(observations)
        spare.surprise(c, a, r)
        spare.evaluate_action(c, a)
        spare.add(c, a, r)

    observe_ms, _ = _times_ms(observe, 30)

    agent_memory = AgentConfig().memory
    default_ms = default_diff = None
    if n <= agent_memory.capacity:
        users = dataclasses.replace(agent_memory, context_dim=D_C, response_dim=D_R)
        used = [KernelMemory.from_samples(*d, users) for d in data]
        default_ms, _ = _times_ms(lambda: _decide(used, traces, next(it), rng), 20)
        default_diff = max(
            float(np.max(np.abs(m.evaluate(contexts[2]).info - dense_info(m, contexts[2]))))
            for m in used
        )
    floor = 2 * floor_ms(n)  # one Gram read per rule type

    query = contexts[1]
    full = n <= NAIVE_FULL_MAX
    if full:
        fast = [m.evaluate(query).info for m in mems]
        t0 = time.perf_counter()
        naive = [naive_pooled(m, query) for m in mems]
        elapsed = time.perf_counter() - t0
        evaluated, compared = 2 * N_ACTIONS, "pooled I, 125 actions, both memories"
    else:
        # Each action's own I: the same estimator with exact matching everywhere.
        own = dataclasses.replace(cfg, density_action_bandwidth=0.0)
        plain = KernelMemory.from_samples(*data[0], own)
        picked = np.arange(0, N_ACTIONS, 25)
        fast = [plain.evaluate(query).info[picked]]
        t0 = time.perf_counter()
        naive = [naive_info(plain, query, picked)[0]]
        elapsed = time.perf_counter() - t0
        evaluated, compared = len(picked), f"own I, {len(picked)} actions, one memory"
    naive_ms = 1e3 * elapsed * (2 * N_ACTIONS) / evaluated
    diff = max(float(np.max(np.abs(f - v))) for f, v in zip(fast, naive, strict=True))
    return {
        "N": n,
        "decision_ms": None if default_ms is None else round(default_ms, 4),
        "floor_ms": round(floor, 4),
        "ratio_to_floor": None if default_ms is None else round(default_ms / floor, 3),
        "max_abs_diff": default_diff,
        "agent_default": next(k for k, v in MEMORY_VARIANTS.items() if v == agent_memory),
        "capacity": agent_memory.capacity,
        "decision_includes": "2 memories x 125 actions: I, trust, ruled, habit, motiv, argmax",
        "pooled_decision_ms": round(decision_ms, 4),
        "pooled_decision_cpu_ms": round(decision_cpu, 4),
        "update_ms": round(update_ms, 4),
        "observe_ms": round(observe_ms, 4),
        "naive_ms": round(naive_ms, 1),
        "speedup_vs_naive": round(naive_ms / decision_ms, 1),
        "pooled_max_abs_diff": diff,
        "compared": compared,
        "naive_extrapolated": not full,
    }


def growth_exponent(
    previous: dict[str, object] | None, row: dict[str, object], key: str = "decision_ms"
) -> float | None:
    """Local exponent ``k`` of ``row[key] ∝ N^k`` from the previous size to this one.

    The median timings of one run are compared, so both sides share the
    machine's state. None for the first size or where a timing is missing.
    """
    if previous is None or previous.get(key) is None or row.get(key) is None:
        return None
    t0, t1 = float(previous[key]), float(row[key])  # type: ignore[arg-type]
    n0, n1 = float(previous["N"]), float(row["N"])  # type: ignore[arg-type]
    return round(math.log(t1 / t0) / math.log(n1 / n0), 3)


def main() -> None:
    """Print one JSON line per size (``SIZES``, or the sizes given as arguments)."""
    sizes = [int(x) for x in sys.argv[1:]] or list(SIZES)
    # One core, as the targets say and as a session runs the agent (the naive
    # reference's BLAS would otherwise take both).
    with threadpool_limits(1):
        previous: dict[str, object] | None = None
        for n in sizes:
            row = run(n)
            row["growth_exponent"] = growth_exponent(previous, row)
            row["pooled_growth_exponent"] = growth_exponent(previous, row, "pooled_decision_ms")
            print(json.dumps(row), flush=True)
            previous = row


if __name__ == "__main__":
    main()

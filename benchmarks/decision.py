"""Time one agent decision and one memory update against naive scipy KDEs.

For each memory size N: two kernel memories (partner and ball rule types), each
with N random samples (context dim 6, response dim 3, actions uniform over the
125), the agent's fast memory variant (``AgentConfig().memory`` with exact action
match in the conditional, an action kernel of 0.1 on p(c, a) and I pooled with
it over neighbouring actions; prior
weight 1, leave-one-out I, twice Scott's bandwidths, truncation τ = 25 nats),
and a habit trace of N increments. ``kept_fraction`` is the share of samples within τ of
their action's largest weight at the query context, ``max_abs_diff_exact`` the
largest |ΔI| against the same memory with ``truncation = inf``.
``dense_decision_ms`` (N <= 4096, that path's capacity) times the same decision
with the agent's default memory, whose action kernel of 0.1 is in the
conditional as well (``action_bandwidth``); N = 4000 is in ``SIZES`` for it.
``naive_ms``, ``speedup_vs_naive`` and ``max_abs_diff`` are of the fast variant;
``max_abs_diff`` compares its exact-match I before pooling, which is what the
naive baseline computes.
One *decision* is, for both memories, I, trust, ruled, habit and motiv of all
125 actions, then the argmax. One *update* is adding one sample to one memory.

The naive baseline computes the same I with ``scipy.stats.gaussian_kde`` (one
KDE per action for p(c, a) and p(c, a, r), one for p(r), each rebuilt per
action; our bandwidths, set by evaluating the KDEs on whitened data with
identity kernel covariance; the leave-one-out removal of each response's own
kernel written out) on the identical samples. At large N it is run on a
subsample of actions of one memory and extrapolated to 2 × 125 actions; the
JSON says so.

``growth_exponent`` is the local exponent k of ``decision_ms ∝ N^k`` from the
previous N of the same run (None for the first); the target "no faster than
linear" is k <= 1.

Run: ``python benchmarks/decision.py`` (one JSON line per N).
"""

from __future__ import annotations

import dataclasses
import json
import math
import time

import numpy as np
from scipy.stats import gaussian_kde
from threadpoolctl import threadpool_limits

from cocreate_ma.agent.actions import N_ACTIONS
from cocreate_ma.agent.agent import AgentConfig
from cocreate_ma.agent.density import KernelMemory
from cocreate_ma.agent.indices import HabitTrace, act, motiv, ruled, trust

SIZES = (1000, 4000, 5000, 10_000, 20_000)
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


def naive_info(mem: KernelMemory, context: np.ndarray, actions: np.ndarray) -> np.ndarray:
    """I(c, a; R) for ``actions`` from scipy KDEs, recomputing everything per action."""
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
    for k, action in enumerate(actions):
        kde_r = _identity_kde(zr.T)  # naive: rebuilt per action
        sel = a == action
        evals = np.vstack([zr[sel], prior / h_r])
        inside = np.all((evals * h_r >= 0) & (evals * h_r <= 1), axis=1)
        log_prior = np.where(inside, math.log(w0) if w0 > 0 else -np.inf, -np.inf)
        n_a = int(sel.sum())
        loo = True
        own_k = np.zeros(len(evals))
        if loo:  # leave-one-out: remove each stored response's own kernel
            own_k[:n_a] = math.exp(-0.5 * D_R * math.log(2 * math.pi) - log_hr)
        kde_marg = np.exp(math.log(n) + kde_r.logpdf(evals.T) - log_hr)  # type: ignore[attr-defined]
        log_marg = np.log(np.exp(log_prior) + kde_marg - own_k)
        log_marg[:n_a] -= math.log(n - loo + w0)
        log_marg[n_a:] -= math.log(n + w0)
        if n_a == 0:
            out[k] = float(np.mean(-log_marg))
            continue
        kde_c = _identity_kde(zc[sel].T)
        kde_joint = _identity_kde(np.hstack([zc[sel], zr[sel]]).T)
        log_count = math.log(n_a) + float(kde_c.logpdf(z[:, None])[0]) + log_2pi_c  # type: ignore[attr-defined]
        log_z = float(np.logaddexp(log_count, math.log(w0))) if w0 > 0 else log_count
        joint_pts = np.hstack([np.tile(z, (len(evals), 1)), evals]).T
        log_cond = math.log(n_a) + log_2pi_c + kde_joint.logpdf(joint_pts) - log_hr  # type: ignore[attr-defined]
        w_raw = np.exp(-0.5 * ((zc[sel] - z) ** 2).sum(axis=1))
        own_w = np.concatenate([w_raw, np.zeros(len(prior))]) if loo else np.zeros(len(evals))
        log_cond = np.log(np.exp(log_cond) - own_w * own_k + np.exp(log_prior))
        log_cond -= np.log(np.exp(log_z) - own_w)
        w = w_raw / math.exp(log_z)
        ratio = log_cond - log_marg
        pi0 = math.exp(math.log(w0) - log_z) if w0 > 0 else 0.0
        out[k] = float(w @ ratio[:n_a]) + pi0 * float(ratio[n_a:].mean())
    return out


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
    """Median and minimum wall time of ``fn()`` over ``reps`` calls, in ms."""
    times = []
    for _ in range(reps):
        t0 = time.perf_counter()
        fn()  # type: ignore[operator]
        times.append(time.perf_counter() - t0)
    return 1e3 * float(np.median(times)), 1e3 * float(np.min(times))


def run(n: int, seed: int = 0) -> dict[str, object]:
    rng = np.random.default_rng(seed)
    cfg = dataclasses.replace(
        AgentConfig().memory,
        capacity=2 * n,
        action_bandwidth=0.0,
        density_action_bandwidth=0.1,
        pool_info=True,
    )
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
    decision_ms, decision_min = _times_ms(lambda: _decide(mems, traces, next(it), rng), 80)
    new = iter(
        zip(
            rng.random((30, D_C)),
            rng.integers(0, N_ACTIONS, 30),
            rng.random((30, D_R)),
            strict=True,
        )
    )
    update_ms, update_min = _times_ms(lambda: mems[0].add(*next(new)), 30)

    dense_ms = dense_min = None
    if n <= 4096:  # the dense action-kernel path's capacity
        dense_cfg = dataclasses.replace(
            cfg, action_bandwidth=0.1, density_action_bandwidth=None, pool_info=False, capacity=4096
        )
        dense = [KernelMemory.from_samples(*d, dense_cfg) for d in data]
        dense_ms, dense_min = _times_ms(lambda: _decide(dense, traces, next(it), rng), 20)

    query = contexts[1]
    full = n <= 5000
    naive_actions = np.arange(N_ACTIONS) if full else np.arange(0, N_ACTIONS, 25)
    # The estimator itself, before pooling over actions (what naive_info
    # computes), on the same samples (the timed memories have had updates).
    unpooled = dataclasses.replace(cfg, pool_info=False)
    plain = [KernelMemory.from_samples(*d, unpooled) for d in data]
    fast = [m.evaluate(query).info for m in plain]
    t0 = time.perf_counter()
    naive = [naive_info(m, query, naive_actions) for m in (plain if full else plain[:1])]
    elapsed_ms = 1e3 * (time.perf_counter() - t0)
    evaluated = len(naive) * len(naive_actions)
    naive_ms = elapsed_ms * (2 * N_ACTIONS) / evaluated
    diff = max(
        float(np.max(np.abs(f[naive_actions] - v))) for f, v in zip(fast, naive, strict=False)
    )
    return {
        "N": n,
        "decision_ms": round(decision_ms, 4),
        "update_ms": round(update_ms, 4),
        "decision_ms_min": round(decision_min, 4),
        "update_ms_min": round(update_min, 4),
        "naive_ms": round(naive_ms, 1),
        "speedup_vs_naive": round(naive_ms / decision_ms, 1),
        "max_abs_diff": diff,
        "dense_decision_ms": None if dense_ms is None else round(dense_ms, 4),
        "dense_decision_ms_min": None if dense_min is None else round(dense_min, 4),
        "naive_actions_evaluated": evaluated,
        "naive_extrapolated": not full,
        "decision_includes": "2 memories x 125 actions: I, trust, ruled, habit, motiv, argmax",
    }


def main() -> None:
    # One core, as the targets say and as run_session runs the agent: a
    # multithreaded BLAS makes these small products slower, not faster.
    with threadpool_limits(1):
        previous: dict[str, object] | None = None
        for n in SIZES:
            row = run(n)
            row["growth_exponent"] = growth_exponent(previous, row)
            print(json.dumps(row), flush=True)
            previous = row


def growth_exponent(previous: dict[str, object] | None, row: dict[str, object]) -> float | None:
    """Local exponent ``k`` of ``decision_ms ∝ N^k`` from the previous size to this one.

    ``k <= 1`` is growth no faster than linear; the median timings of one run
    are compared, so both sides share the machine's state.
    """
    if previous is None:
        return None
    t0, t1 = float(previous["decision_ms"]), float(row["decision_ms"])  # type: ignore[arg-type]
    n0, n1 = float(previous["N"]), float(row["N"])  # type: ignore[arg-type]
    return round(math.log(t1 / t0) / math.log(n1 / n0), 3)


if __name__ == "__main__":
    main()

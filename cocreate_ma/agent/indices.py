"""The paper's indices as pure, vectorised functions (eqs. 1, 2, 4, 5, 6).

``trust = q^β``, ``ruled = I · trust``, ``motiv = ruled · exp(-habit)``,
``Δhabit = h(H(R|c,a) - surprise)`` and ``act = argmax_a Σ_k motiv_k``.

What is raised to β. The paper writes ``p(c, a)^β``, but
a density's magnitude carries the units of the context: scaling the context by
``s`` (or changing the bandwidths) multiplies ``p(c, a)`` by ``s^-d_c``, and
``β`` would then mean something different for every feature choice. We raise
``q(c, a) = p(c, a) · (2π)^(d_c/2) Π h_c = count(c, a) / N`` instead: the
density times the volume of one context kernel, i.e. the *fraction of the
remembered samples* that sit at (c, a) in sample equivalents (a sample at
exactly (c, a) adds ``1/N``). It is proportional to ``p(c, a)`` for fixed
bandwidths — the paper's shape — lies in [0, 1] with exact action matching,
and is unchanged when the context and its bandwidths are rescaled together, so
``β`` has one meaning across scenarios.

Habit over a continuous context: :class:`HabitTrace`
keeps every increment with the (c, a) where it happened and reads
``habit(c, a) = max(0, Σ_k K_a[a, a_k] exp(-|c - c_k|² / 2h²) Δ_k)``. The
context kernel peaks at 1, so a context that recurs exactly gets the paper's
discrete habit back; increments are stored *after* the clamp at their own
point (``Δ_k = max(Δ, -habit(c_k, a_k))``), which reproduces the paper's
"never below 0" sequential clamp there.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from functools import partial

import numpy as np

from cocreate_ma.agent import kernels as fx
from cocreate_ma.agent.actions import N_ACTIONS, action_kernel

__all__ = [
    "HABIT_FUNCTIONS",
    "HabitFn",
    "HabitTrace",
    "act",
    "delta_habit",
    "linear_h",
    "motiv",
    "ruled",
    "step_h",
    "tanh_h",
    "trust",
]

#: Translation from information (nats) to habituation: monotone, ``h(0) = 0``.
HabitFn = Callable[[np.ndarray], np.ndarray]


def trust(log_count: np.ndarray, n_total: int, beta: float) -> np.ndarray:
    """Return ``trust = q^β`` with ``q = count / N`` (see module doc).

    Args:
        log_count: ``log count(c, a)``, the kernel mass at (c, a) in sample
            equivalents (``ActionStats.log_count``); ``-inf`` for none.
        n_total: Number of samples in the memory.
        beta: Exponent, ``0 < β < 1`` in the paper.

    Returns:
        Trust per action, in [0, 1] for exact action matching; 0 for an empty memory.
    """
    log_count = np.asarray(log_count, dtype=float)
    if n_total <= 0:
        return np.zeros_like(log_count)
    out: np.ndarray = fx.exp(beta * (log_count - fx.log(n_total)))
    return out


def trust_with_prior(
    log_count: np.ndarray, n_total: int, beta: float, prior_count: float
) -> np.ndarray:
    """Return ``trust = q^β`` with ``q = (count + κ) / (N + κ A)`` over ``A`` actions.

    :func:`trust` with a pseudo-count ``κ = prior_count`` at every action: an
    untried action starts with the trust of ``κ`` samples, which fades as
    the memory fills. It is the trust-side twin of the memory's prior
    pseudo-observation, and lets the agent's phase 1 reach beyond the
    postures it happened to try first.

    Args:
        log_count: ``log count(c, a)`` per action (``-inf`` for none).
        n_total: Number of samples in the memory.
        beta: Exponent.
        prior_count: ``κ > 0``, in sample equivalents per action.
    """
    log_count = np.asarray(log_count, dtype=float)
    count = fx.exp(log_count) + prior_count
    total = n_total + prior_count * log_count.shape[-1]
    out: np.ndarray = fx.exp(beta * (fx.log(count) - fx.log(np.asarray(total, dtype=float))))
    return out


def ruled(info: np.ndarray, trust_: np.ndarray) -> np.ndarray:
    """Return response-predictability ``ruled = I · trust`` (eq. 2)."""
    out: np.ndarray = np.asarray(info, dtype=float) * trust_
    return out


def motiv(ruled_: np.ndarray, habit: np.ndarray) -> np.ndarray:
    """Return motivation ``motiv = ruled · exp(-habit)`` (eq. 1)."""
    out: np.ndarray = np.asarray(ruled_, dtype=float) * fx.exp(-np.asarray(habit, dtype=float))
    return out


def _step(x: np.ndarray, gamma: float) -> np.ndarray:
    out: np.ndarray = np.where(np.asarray(x) > 0, gamma, 0.0)
    return out


def _linear(x: np.ndarray, gamma: float) -> np.ndarray:
    out: np.ndarray = gamma * np.asarray(x, dtype=float)
    return out


def _tanh(x: np.ndarray, gamma: float) -> np.ndarray:
    out: np.ndarray = gamma * fx.tanh(np.asarray(x, dtype=float))
    return out


def step_h(gamma: float) -> HabitFn:
    """The paper's ``h``: ``γ`` for a positive argument, else 0.

    With habit clamped at 0 this never dishabituates: an unpredicted response
    adds nothing, so habit only grows.
    """
    return partial(_step, gamma=gamma)


def linear_h(gamma: float) -> HabitFn:
    """``h(x) = γ x``: habituates on predicted, dishabituates on surprising responses."""
    return partial(_linear, gamma=gamma)


def tanh_h(gamma: float) -> HabitFn:
    """``h(x) = γ tanh(x)``: smooth, bounded by ``±γ`` per observation."""
    return partial(_tanh, gamma=gamma)


#: The habit functions by name (each takes ``γ``); all picklable.
HABIT_FUNCTIONS: dict[str, Callable[[float], HabitFn]] = {
    "step": step_h,
    "linear": linear_h,
    "tanh": tanh_h,
}


def delta_habit(entropy: np.ndarray, surprise: np.ndarray, h: HabitFn) -> np.ndarray:
    """Return ``Δhabit = h(H(R|c,a) - surprise)`` (eq. 5).

    A positive argument means the response was more predictable than the
    conditional's average. Where either input is undefined (NaN: no data and no
    prior) the increment is 0.
    """
    x = np.asarray(entropy, dtype=float) - np.asarray(surprise, dtype=float)
    out: np.ndarray = np.where(np.isnan(x), 0.0, h(np.nan_to_num(x)))
    return out


def act(motivs: Sequence[np.ndarray], rng: np.random.Generator) -> int:
    """Return ``argmax_a Σ_k motiv_k(c, a)`` (eq. 6); exact ties broken by ``rng``.

    NaN motivation counts as ``-inf``.
    """
    total = np.sum([np.asarray(m, dtype=float) for m in motivs], axis=0)
    total = np.where(np.isnan(total), -np.inf, total)
    best = np.flatnonzero(total == total.max())
    return int(best[0] if len(best) == 1 else rng.choice(best))


class HabitTrace:
    """Habit over a continuous context: a kernel-weighted sum of past increments.

    Args:
        context_dim: Dimension of the context.
        bandwidth: Context kernel bandwidth (scalar or per dimension); settable
            later with :meth:`set_bandwidth` (e.g. to follow the memory's).
        action_bandwidth: Action kernel bandwidth in posture units (0: exact match).
        capacity: Most increments kept; the oldest is dropped beyond it.
    """

    def __init__(
        self,
        context_dim: int,
        bandwidth: float | np.ndarray = 0.1,
        action_bandwidth: float = 0.0,
        capacity: int = 20_000,
    ) -> None:
        self.context_dim = context_dim
        self.capacity = capacity
        self._ka = action_kernel(action_bandwidth)
        # Peak 1 per action: an increment counts fully at its own action.
        self._ka = self._ka / np.diag(self._ka)[None, :]
        self._exact = not action_bandwidth
        self._h = np.broadcast_to(np.asarray(bandwidth, float), (context_dim,)).copy()
        # A ring buffer: slot order is irrelevant to the sums, ``_next`` is the oldest.
        self._c = np.zeros((capacity, context_dim))
        self._z = np.zeros((capacity, context_dim))
        self._z_sq = np.zeros(capacity)
        self._a = np.zeros(capacity, dtype=np.intp)
        self._d = np.zeros(capacity)
        self._n = 0
        self._next = 0

    def __len__(self) -> int:
        return self._n

    @property
    def bandwidth(self) -> np.ndarray:
        """The context kernel bandwidth (a copy)."""
        return self._h.copy()

    def set_bandwidth(self, bandwidth: float | np.ndarray) -> None:
        """Change the context bandwidth (stored increments keep their raw contexts)."""
        self._h = np.broadcast_to(np.asarray(bandwidth, float), (self.context_dim,)).copy()
        self._z = self._c / self._h
        self._z_sq = (self._z**2).sum(axis=1)

    def habit(self, context: np.ndarray) -> np.ndarray:
        """Return ``habit(c, a)`` for all 125 actions at ``context``, each ``>= 0``."""
        n = self._n
        if not n:
            return np.zeros(N_ACTIONS)
        z = np.asarray(context, dtype=float) / self._h
        return fx.habit_read(z, self._z, self._z_sq, self._a, self._d[:n], self._ka, self._exact)

    def add(self, context: np.ndarray, action: int, delta: float) -> float:
        """Record an increment at (c, a); return the increment actually applied.

        The increment is clamped so that habit at (c, a) itself stays ``>= 0``;
        beyond ``capacity`` increments the oldest is dropped.
        """
        current = float(self.habit(context)[action])
        applied = max(float(delta), -current)
        if applied == 0.0:
            return 0.0
        i = self._next
        self._c[i] = context
        self._z[i] = self._c[i] / self._h
        self._z_sq[i] = float((self._z[i] ** 2).sum())
        self._a[i], self._d[i] = action, applied
        self._next = (i + 1) % self.capacity
        self._n = min(self._n + 1, self.capacity)
        return applied

    def _chronological(self) -> np.ndarray:
        if self._n < self.capacity:
            return np.arange(self._n)
        return (np.arange(self.capacity) + self._next) % self.capacity

    def state_dict(self) -> dict[str, np.ndarray]:
        """Return the state as a dict of numpy arrays (copies, oldest first).

        ``"ring_next"`` is the ring buffer's write position, so that a full trace
        reloads into the same slots (sums in the same order, bitwise equal).
        """
        order = self._chronological()
        return {
            "contexts": self._c[order],
            "actions": self._a[order],
            "increments": self._d[order],
            "bandwidth": self._h.copy(),
            "ring_next": np.asarray(self._next, dtype=np.int64),
        }

    def load_state_dict(self, state: dict[str, np.ndarray]) -> None:
        """Restore a state saved by :meth:`state_dict` (keeps the newest ``capacity``).

        ``"ring_next"`` is optional; without it the increments fill the slots
        from 0.
        """
        n = min(len(state["increments"]), self.capacity)
        slots = np.arange(n)
        nxt = n % self.capacity
        same_size = len(state["increments"]) == n == self.capacity
        if "ring_next" in state and same_size:
            nxt = int(state["ring_next"]) % self.capacity
            slots = (slots + nxt) % self.capacity
        self._c[slots] = state["contexts"][len(state["contexts"]) - n :]
        self._a[slots] = state["actions"][len(state["actions"]) - n :]
        self._d[slots] = state["increments"][len(state["increments"]) - n :]
        self._n, self._next = n, nxt
        self.set_bandwidth(state["bandwidth"])

"""The habit trace's read at one context, in one compiled call.

:func:`habit_read` is :meth:`~cocreate_ma.agent.indices.HabitTrace.habit`'s
arithmetic step for step (the context kernel as ``|z_k|² - 2 z_k·z + |z|²``,
``np.bincount``'s sums in increment order, the action kernel's product and
the clamp at 0 with numpy's maximum), so its values are the same bits.
"""

from __future__ import annotations

import numpy as np

from cocreate_ma.agent.kernels.elementwise import _POW2, _exp_flat
from cocreate_ma.agent.kernels.jit import jit
from cocreate_ma.agent.kernels.joint import _log_gauss, _max
from cocreate_ma.agent.kernels.products import _matvec

__all__ = ["habit_read"]


@jit
def _habit(
    z: np.ndarray,
    zz: float,
    zs: np.ndarray,
    zs_sq: np.ndarray,
    acts: np.ndarray,
    d: np.ndarray,
    ka: np.ndarray,
    exact: bool,
    pow2: np.ndarray,
) -> np.ndarray:
    n = len(d)
    arg = np.empty(n)
    for i in range(n):
        arg[i] = _log_gauss(zs[i], zs_sq[i], z, zz)
    w = np.empty(n)
    _exp_flat(arg, w, pow2)
    per = np.zeros(ka.shape[0])
    for i in range(n):
        per[acts[i]] += w[i] * d[i]
    if not exact:
        smooth = np.empty(ka.shape[0])
        _matvec(ka, per, smooth)
        per = smooth
    for k in range(len(per)):
        per[k] = _max(per[k], 0.0)
    return per


def habit_read(
    z: np.ndarray,
    zs: np.ndarray,
    zs_sq: np.ndarray,
    acts: np.ndarray,
    d: np.ndarray,
    ka: np.ndarray,
    exact: bool,
) -> np.ndarray:
    """``max(0, Σ_b ka[a, b] Σ_k [acts_k = b] exp(-|z - zs_k|² / 2) d_k)`` for every action ``a``.

    Args:
        z: (d_c,) the context over the bandwidth.
        zs: (≥ n, d_c) the increments' contexts over the bandwidth.
        zs_sq: (≥ n,) their squared norms.
        acts: (≥ n,) the increments' actions.
        d: (n,) the increments.
        ka: (A, A) the action kernel (not applied if ``exact``).
        exact: Exact action matching.
    """
    return np.asarray(_habit(z, float((z * z).sum()), zs, zs_sq, acts, d, ka, bool(exact), _POW2))

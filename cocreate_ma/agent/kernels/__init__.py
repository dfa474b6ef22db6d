"""Arithmetic that gives the same bits on every x86-64 CPU.

Three things in a plain numpy program change their last bits with the CPU:
BLAS picks its kernel (and with it the order of a dot product's sums) by
CPU; numpy's ``exp``, ``log`` and ``power`` take an AVX-512 path where the CPU
has one; and the C library's ``exp``, ``log`` and ``pow`` (behind ``math.*``
and numpy's other paths) have a variant for CPUs with FMA. One flipped bit
can flip one of the agent's choices, and the session then takes another
path. Everything the agent's state depends on therefore goes through this
package:

* :func:`exp` and :func:`log` are fdlibm's algorithms written out with
  ``+ - * /`` only, each rounded as IEEE 754 requires (numba without
  fastmath emits no fused multiply-add, and vector lanes are independent, so
  the vector width the CPU offers does not matter). Both are within one
  unit in the last place of the exact value
  (:mod:`~cocreate_ma.agent.kernels.elementwise`).
* :func:`matmul`, :func:`matvec`, :func:`symv` and the other products sum
  over the inner index in ascending order, for every CPU, instead of calling
  BLAS (:mod:`~cocreate_ma.agent.kernels.products`); :func:`grid_product`
  applies a kernel that factorises over the action grid axis by axis, each
  pass's five terms in order (:mod:`~cocreate_ma.agent.kernels.grid`).
* :func:`tiled_block_sums` sums a symmetric matrix's rows by label from
  its lower triangle's tiles, each output's terms in ascending order
  (:mod:`~cocreate_ma.agent.kernels.tiles`).
* :func:`loo_row_sums` is the joint estimator's element-wise work and its
  ordered row sums in one pass (:mod:`~cocreate_ma.agent.kernels.rows`);
  :func:`joint_pass` is the joint estimator's whole pass for one context,
  these kernels' steps in one compiled call (:mod:`~cocreate_ma.agent.kernels.joint`),
  and :func:`joint_log_conditional` and :func:`joint_add_caches` its score of
  one observation and its caches of a new sample
  (:mod:`~cocreate_ma.agent.kernels.observe`); :func:`habit_read` is the
  habit trace's read (:mod:`~cocreate_ma.agent.kernels.habit`).

numpy's own element-wise arithmetic and reductions (``+``, ``*``,
``add.reduce``, ``maximum``, ``bincount``) already give the same bits
everywhere and are used as they are. Compiled functions are cached on disk
(numba ``cache=True``), so a new process does not compile them again.
"""

from cocreate_ma.agent.kernels.elementwise import (
    X,
    exp,
    log,
    log1p,
    logaddexp,
    logsumexp,
    power,
    tanh,
)
from cocreate_ma.agent.kernels.grid import grid_product
from cocreate_ma.agent.kernels.habit import habit_read
from cocreate_ma.agent.kernels.joint import joint_pass
from cocreate_ma.agent.kernels.observe import joint_add_caches, joint_log_conditional
from cocreate_ma.agent.kernels.products import (
    batched_matvec,
    matmul,
    matvec,
    packed_symv,
    symv,
    weighted_row_sums,
)
from cocreate_ma.agent.kernels.rows import loo_row_sums
from cocreate_ma.agent.kernels.tiles import (
    TILE,
    n_tiles,
    tiled_block_sums,
    tiled_set_lines,
    tiled_to_dense,
)

__all__ = [
    "TILE",
    "X",
    "batched_matvec",
    "exp",
    "grid_product",
    "habit_read",
    "joint_add_caches",
    "joint_log_conditional",
    "joint_pass",
    "log",
    "log1p",
    "logaddexp",
    "logsumexp",
    "loo_row_sums",
    "matmul",
    "matvec",
    "n_tiles",
    "packed_symv",
    "power",
    "symv",
    "tanh",
    "tiled_block_sums",
    "tiled_set_lines",
    "tiled_to_dense",
    "weighted_row_sums",
]

"""Back-ends of the kernel memory (definitions in :mod:`cocreate_ma.agent.density`).

``samples`` holds the samples and their bandwidths, ``store`` what the
back-ends share on them (the marginal, the scores, the state); ``pooled`` (the
exact-match conditional, its per-action ``blocks`` in the ``block_forms`` of
their Gram matrices) and ``joint`` (the dense joint action kernel) compute
the estimates with ``estimator``'s arithmetic.
"""

from cocreate_ma.agent.memory.config import ActionStats, MemoryConfig
from cocreate_ma.agent.memory.joint import JointMemory
from cocreate_ma.agent.memory.pooled import PooledMemory
from cocreate_ma.agent.memory.store import KernelMemory

__all__ = ["ActionStats", "JointMemory", "KernelMemory", "MemoryConfig", "PooledMemory"]

"""The co-creation model: kernel memories, the paper's indices and the agent.

numpy, and numba for the kernels whose bits must not depend on the CPU
(:mod:`cocreate_ma.agent.kernels`); never imports the physics.
"""

from cocreate_ma.agent.actions import LEVELS, N_ACTIONS, action_grid, action_index, action_kernel
from cocreate_ma.agent.agent import CoCreationAgent
from cocreate_ma.agent.config import BALL_RULE, PARTNER_RULE, AgentConfig, RuleSpec
from cocreate_ma.agent.density import ActionStats, KernelMemory, MemoryConfig
from cocreate_ma.agent.memory.config import MEMORY_VARIANTS

__all__ = [
    "BALL_RULE",
    "LEVELS",
    "MEMORY_VARIANTS",
    "N_ACTIONS",
    "PARTNER_RULE",
    "ActionStats",
    "AgentConfig",
    "CoCreationAgent",
    "KernelMemory",
    "MemoryConfig",
    "RuleSpec",
    "action_grid",
    "action_index",
    "action_kernel",
]

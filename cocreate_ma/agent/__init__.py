"""The co-creation model: kernel memories, the paper's indices and the agent.

Pure numpy; never imports the physics.
"""

from cocreate_ma.agent.actions import LEVELS, N_ACTIONS, action_grid, action_index, action_kernel
from cocreate_ma.agent.agent import (
    BALL_RULE,
    PARTNER_RULE,
    AgentConfig,
    CoCreationAgent,
    RuleSpec,
)
from cocreate_ma.agent.density import ActionStats, KernelMemory, MemoryConfig

__all__ = [
    "BALL_RULE",
    "LEVELS",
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

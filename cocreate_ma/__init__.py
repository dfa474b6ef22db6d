"""cocreate_ma: two players co-creating interaction games with a ball.

``parallel_env(**kwargs)`` returns the PettingZoo parallel environment,
``env(**kwargs)`` its AEC form. Both are also registered with PettingZoo's
registry as ``cocreate/CoCreation-v0``. The physics is imported only when an
environment is made, so players (the agent, partners) import this package
without pybullet.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

__version__ = "0.5.0"

if TYPE_CHECKING:
    from pettingzoo import AECEnv

    from cocreate_ma.environment.parallel import CoCreationEnv

ENV_ID = "cocreate/CoCreation-v0"


def parallel_env(**kwargs: Any) -> CoCreationEnv:
    """Make the parallel environment (:class:`~cocreate_ma.environment.parallel.CoCreationEnv`)."""
    from cocreate_ma.environment.parallel import CoCreationEnv

    return CoCreationEnv(**kwargs)


def env(**kwargs: Any) -> AECEnv[str, Any, Any]:
    """Make the AEC form of the environment (PettingZoo's conversion wrapper).

    A bad action raises ``ValueError`` on the step that receives it.
    """
    from pettingzoo.utils.wrappers import OrderEnforcingWrapper

    from cocreate_ma.environment.aec import CheckedAEC

    return OrderEnforcingWrapper(CheckedAEC(parallel_env(**kwargs)))


def _register() -> None:
    try:
        from pettingzoo import aec_registry, parallel_registry, register
    except ImportError:  # pragma: no cover - PettingZoo without a registry
        return
    if ENV_ID not in parallel_registry:
        register("parallel", ENV_ID, entry_point="cocreate_ma:parallel_env")
    if ENV_ID not in aec_registry:
        register("aec", ENV_ID, entry_point="cocreate_ma:env")


_register()

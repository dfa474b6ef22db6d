"""The env's AEC form, ``cocreate_ma.env()``: PettingZoo's conversion, checked per step.

:class:`CheckedAEC` checks each action on the step that receives it, with
:meth:`~cocreate_ma.environment.parallel.CoCreationEnv.check_action`.
"""

from __future__ import annotations

from typing import Any

from pettingzoo.utils.conversions import parallel_to_aec_wrapper

__all__ = ["CheckedAEC"]


class CheckedAEC(parallel_to_aec_wrapper):  # type: ignore[misc]
    """PettingZoo's AEC form of the env, rejecting a bad action on its own step.

    PettingZoo's wrapper only collects actions until the last seat has acted,
    so a NaN for ``seat_0`` would surface on ``seat_1``'s step; here it
    raises ``ValueError`` on the step that receives it, and is not kept.
    """

    def step(self, action: Any) -> None:
        """Take the selected seat's action (None for a finished seat)."""
        agent = self.agent_selection
        if action is not None and not (self.terminations[agent] or self.truncations[agent]):
            self.env.check_action(agent, action)
        super().step(action)

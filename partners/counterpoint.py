"""``counterpoint``: moves in counterpoint (complementary arms)."""

from __future__ import annotations

from typing import Any

from cocreate_ma.world.observation import View
from partners.human import RELEASED, HumanLikePartner


class Counterpoint(HumanLikePartner):
    """A person who pulls back when the other extends and extends when it pulls back.

    Responses:

    - **pull_back**: the other's reach is above ``extended`` -> my hand to
      ``low_reach``.
    - **extend**: the other's reach is below ``retracted`` -> my hand to
      ``high_reach``. Between the thresholds the current response goes on.

    The hand stays open: this partner plays with arms, not with the ball.

    Args:
        extended: The other's reach that reads as "extended".
        retracted: The other's reach that reads as "pulled back".
        low_reach: Where I pull back to.
        high_reach: Where I extend to.
        **timing: :class:`~partners.human.HumanLikePartner` timing parameters.
    """

    def __init__(
        self,
        extended: float = 0.6,
        retracted: float = 0.4,
        low_reach: float = 0.2,
        high_reach: float = 0.8,
        **timing: Any,
    ) -> None:
        if not retracted <= extended:
            raise ValueError(
                f"Counterpoint: retracted ({retracted}) must be <= extended ({extended})"
            )
        self.extended, self.retracted = float(extended), float(retracted)
        self.low_reach, self.high_reach = float(low_reach), float(high_reach)
        super().__init__(**timing)

    def choose(self, view: View) -> str:
        """Do the opposite of the other's arm."""
        if view.other_reach > self.extended:
            return "pull_back"
        if view.other_reach < self.retracted:
            return "extend"
        return self.mode if self.mode in ("pull_back", "extend") else "rest"

    def target(self, mode: str, view: View) -> tuple[float, float, float]:
        """Postures of the modes."""
        if mode == "pull_back":
            return self.low_reach, self.rest[1], RELEASED
        if mode == "extend":
            return self.high_reach, self.rest[1], RELEASED
        return (*self.rest, RELEASED)

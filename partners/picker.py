"""``picker``: picks up what is dropped and hands it back."""

from __future__ import annotations

from typing import Any

from cocreate_ma.world.observation import View
from partners.human import HumanLikePartner, ball_resting, grip_target, within_reach


class Picker(HumanLikePartner):
    """A person who picks up a dropped ball and hands it back.

    Responses:

    - **fetch**: a free ball lies still on the floor within my reach (on
      either side) -> go to it and pick it up.
    - **hold**: I just picked it up -> keep it for ``hold_s``.
    - **offer**: hold it out to the other's hand; let go once the other's hand
      has closed on it. Keeps offering (a person holding out a ball).
    - **rest** otherwise.

    Args:
        hold_s: How long to keep the ball before handing it back.
        **timing: :class:`~partners.human.HumanLikePartner` timing parameters.
    """

    def __init__(self, hold_s: float = 0.6, **timing: Any) -> None:
        self.hold_s = float(hold_s)
        super().__init__(**timing)

    def choose(self, view: View) -> str:
        """Fetch a resting ball; hand back the ball I have."""
        if view.i_hold > 0.5:
            return "hold" if self.since("held", True) < self.hold_s else "offer"
        self.since("held", False)
        if ball_resting(view) and within_reach(view, *grip_target(view)):
            return "fetch"
        return "rest"

    def target(self, mode: str, view: View) -> tuple[float, float, float]:
        """Postures of the modes."""
        return self.target_of_common(mode, view)

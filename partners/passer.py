"""``responsive_passer``: takes an offered ball and passes it back."""

from __future__ import annotations

from typing import Any

from cocreate_ma.world.observation import View
from partners.human import HumanLikePartner, grip_target, within_reach


class ResponsivePasser(HumanLikePartner):
    """A person who takes a ball held out to them and hands it back.

    Responses:

    - **take**: the other holds the ball within my reach -> bring my hand to
      the ball and press the button there (I get it when the other lets go).
    - **hold**: I just got the ball -> pull back and keep it for ``hold_s``.
    - **offer**: then hold it out to the other's hand, and let go once the
      other's hand has closed on it. If nobody takes it within
      ``patience_s``, pull back and wait until the other extends toward me
      (``ask_reach``), then offer again.
    - **fetch**: a dropped ball has lain still within my reach for
      ``fetch_after_s`` -> pick it up (and then offer it back, as above): a
      person who wants to go on playing keeps the ball in play.
    - **rest** otherwise.

    Args:
        hold_s: How long to keep a ball before offering it back.
        fetch_after_s: How long a dropped ball lies within reach before I
            pick it up (``inf``: never).
        patience_s: How long to hold the ball out before giving up.
        ask_reach: The other's reach that reads as asking for the ball.
        **timing: :class:`~partners.human.HumanLikePartner` timing parameters.
    """

    def __init__(
        self,
        hold_s: float = 0.8,
        patience_s: float = 4.0,
        ask_reach: float = 0.6,
        fetch_after_s: float = 1.5,
        **timing: Any,
    ) -> None:
        self.hold_s = float(hold_s)
        self.fetch_after_s = float(fetch_after_s)
        self.patience_s = float(patience_s)
        self.ask_reach = float(ask_reach)
        super().__init__(**timing)

    def choose(self, view: View) -> str:
        """Take an offered ball; hold, then offer back the ball I have."""
        if view.i_hold > 0.5:
            held = self.since("held", True)
            if held < self.hold_s:
                return "hold"
            offered = self.since("offered", self.mode == "offer")
            if self.mode == "offer" and offered > self.patience_s:
                self.memory["gave_up"] = True
            if self.memory.get("gave_up"):
                if view.other_reach < self.ask_reach:
                    return "hold"
                self.memory.pop("gave_up")
            return "offer"
        self.since("held", False)
        self.memory.pop("gave_up", None)
        if view.other_holds > 0.5 and within_reach(view, *grip_target(view)):
            return "take"
        return "fetch" if self.wants_fetch(view, self.fetch_after_s) else "rest"

    def target(self, mode: str, view: View) -> tuple[float, float, float]:
        """Postures of the modes."""
        return self.target_of_common(mode, view)

"""``reacher``: reaches whenever the other extends (the feint's counterpart)."""

from __future__ import annotations

from typing import Any

from cocreate_ma.world.observation import EXTENDED_REACH, RETRACTED_REACH, View
from partners.human import RELEASED, HumanLikePartner, take


class Reacher(HumanLikePartner):
    """A person who reaches out whenever the other reaches out to them.

    Responses:

    - **reach**: the other's hand is extended (reach above ``extended``) ->
      reach toward it; if it holds the ball, go for the ball and press the
      button there (I get the ball if the other lets go).
    - **rest**: the other pulled back (reach below ``retracted``) -> pull back.
      Between the two thresholds the current response goes on.
    - **hold** / **offer**: a ball I got is kept for ``hold_s``, then held out
      to the other's hand and let go once the other has hold of it.
    - **fetch**: a dropped ball has lain still within my reach for
      ``fetch_after_s`` -> pick it up (and offer it back).

    Args:
        extended: The other's reach that reads as "reaching out to me".
        retracted: The other's reach that reads as "pulled back".
        hold_s: How long to keep a ball before handing it back.
        fetch_after_s: How long a dropped ball lies within reach before I
            pick it up (``inf``: never).
        **timing: :class:`~partners.human.HumanLikePartner` timing parameters.
    """

    def __init__(
        self,
        extended: float = EXTENDED_REACH,
        retracted: float = RETRACTED_REACH,
        hold_s: float = 0.8,
        fetch_after_s: float = 1.5,
        **timing: Any,
    ) -> None:
        if not retracted <= extended:
            raise ValueError(f"Reacher: retracted ({retracted}) must be <= extended ({extended})")
        self.extended = float(extended)
        self.retracted = float(retracted)
        self.hold_s = float(hold_s)
        self.fetch_after_s = float(fetch_after_s)
        super().__init__(**timing)

    def choose(self, view: View) -> str:
        """Reach while the other reaches; hand back a ball I got."""
        if view.i_hold > 0.5:
            return "hold" if self.since("held", True) < self.hold_s else "offer"
        self.since("held", False)
        if self.wants_fetch(view, self.fetch_after_s):
            return "fetch"
        if view.other_reach > self.extended:
            return "reach"
        if view.other_reach < self.retracted:
            return "rest"
        return "reach" if self.mode == "reach" else "rest"

    def target(self, mode: str, view: View) -> tuple[float, float, float]:
        """Postures of the modes."""
        if mode == "reach":
            if view.other_holds > 0.5:
                return take(view)
            return view.other_hand_reach - view.geometry.grip_reach, view.other_height, RELEASED
        return self.target_of_common(mode, view)

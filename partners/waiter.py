"""``waiter``: mostly waits; now and then takes an offered ball and gives it back."""

from __future__ import annotations

from typing import Any

from cocreate_ma.world.observation import View
from partners.human import HumanLikePartner, grip_target, within_reach


class Waiter(HumanLikePartner):
    """A reserved person: slow, inattentive, and only sometimes joining in.

    Responses:

    - **take**: the other holds the ball within my reach -> with probability
      ``p_take`` (decided once per offer) take it.
    - **hold** / **offer**: keep a ball for ``hold_s``, then hold it out and
      let go once the other has hold of it.
    - **rest** otherwise (most of the time).

    Slower than the other partners by default: reaction median 0.8 s and
    more lapses.

    Args:
        p_take: Probability of responding to an offer.
        hold_s: How long to keep a ball before handing it back.
        **timing: :class:`~partners.human.HumanLikePartner` timing parameters.
    """

    def __init__(self, p_take: float = 0.3, hold_s: float = 3.0, **timing: Any) -> None:
        if not 0.0 <= p_take <= 1.0:
            raise ValueError(f"Waiter: p_take must be in [0, 1], got {p_take}")
        self.p_take = float(p_take)
        self.hold_s = float(hold_s)
        timing.setdefault("reaction_median_s", 0.8)
        timing.setdefault("lapse_rate_per_s", 0.08)
        super().__init__(**timing)

    def choose(self, view: View) -> str:
        """Rest, unless willing to take this offer; give back a ball I have."""
        if view.i_hold > 0.5:
            return "hold" if self.since("held", True) < self.hold_s else "offer"
        self.since("held", False)
        offered = view.other_holds > 0.5 and within_reach(view, *grip_target(view))
        if not offered:
            self.memory.pop("willing", None)
            return "rest"
        if "willing" not in self.memory:
            self.memory["willing"] = bool(self.rng.random() < self.p_take)
        return "take" if self.memory["willing"] else "rest"

    def target(self, mode: str, view: View) -> tuple[float, float, float]:
        """Postures of the modes."""
        return self.target_of_common(mode, view)

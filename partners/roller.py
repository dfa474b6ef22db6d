"""``roller``: catches a rolling ball and rolls it back."""

from __future__ import annotations

from typing import Any

from cocreate_ma.world.observation import View
from partners.human import (
    PRESSED,
    RELEASED,
    HumanLikePartner,
    ball_is_free,
    ball_resting,
    grip_target,
    near,
    take,
    within_reach,
)

#: The rolling swing starts at the latest this long after lowering began.
LOWER_MAX_S = 1.5


class Roller(HumanLikePartner):
    """A person who rolls the ball back along the floor.

    Responses:

    - **catch**: a free ball rolls toward me along the floor -> put my hand on
      the floor in its path with the button pressed.
    - **fetch**: a free ball lies still within my reach -> pick it up.
    - **lower**: I have the ball -> after ``hold_s``, bring it to the floor
      near my body.
    - **roll**: once there (or :data:`LOWER_MAX_S` after lowering began),
      swing the hand forward along the floor and let go half-way
      (``release_reach``), so the ball rolls to the other side.
    - **rest** otherwise.

    Args:
        hold_s: How long to keep the ball before rolling it back.
        release_reach: Reach at which the rolling swing lets go.
        catch_speed: Ball speed toward me (reach units/s) that reads as "coming".
        **timing: :class:`~partners.human.HumanLikePartner` timing parameters.
    """

    def __init__(
        self,
        hold_s: float = 0.5,
        release_reach: float = 0.45,
        catch_speed: float = 0.2,
        **timing: Any,
    ) -> None:
        self.hold_s = float(hold_s)
        self.release_reach = float(release_reach)
        self.catch_speed = float(catch_speed)
        super().__init__(**timing)

    def choose(self, view: View) -> str:
        """Catch or fetch the ball; roll back the ball I have."""
        if view.i_hold > 0.5:
            if self.since("held", True) < self.hold_s:
                return "hold"
            lowering = self.since("lowering", self.mode == "lower")
            # Motor noise can keep the hand just short of the low point: a person
            # swings anyway once the ball has been low for a moment.
            low = near(view.own_reach, view.own_height, 0.1, 0.0) or lowering > LOWER_MAX_S
            if self.mode == "roll" or (self.mode == "lower" and low):
                return "roll"
            return "lower"
        self.since("held", False)
        if not ball_is_free(view):
            return "rest"
        coming = view.ball_reach_vel < -self.catch_speed and view.ball_height < 0.1
        if coming and view.ball_reach < 1.6:
            return "catch"
        if ball_resting(view) and within_reach(view, *grip_target(view)):
            return "fetch"
        return "rest"

    def target(self, mode: str, view: View) -> tuple[float, float, float]:
        """Postures of the modes."""
        if mode == "catch":
            # Meet the ball a little in front of where it is now, on the floor.
            reach = min(max(view.ball_reach - 0.25, 0.2), 0.8)
            return reach, 0.0, PRESSED
        if mode == "fetch":
            return take(view)
        if mode == "hold":
            return (*self.rest, PRESSED)
        if mode == "lower":
            return 0.1, 0.0, PRESSED
        if mode == "roll":
            grasp = RELEASED if view.own_reach >= self.release_reach else PRESSED
            return 0.9, 0.0, grasp
        return (*self.rest, RELEASED)

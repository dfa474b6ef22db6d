"""Template for a new partner model: copy this file, rename, fill in.

A partner is any class with ``reset(seed)``, ``act(observation) ->
Decision`` and ``observe(step)`` (:class:`cocreate_ma.players.contracts.Player`).
The easiest start is :class:`~partners.human.HumanLikePartner`, which gives
you human timing (reaction delays, motor noise, lapses) and asks two
questions: which *mode* does the situation call for (``choose``), and what
is the target posture of that mode (``target``).

Rules that keep emergence honest: respond only to what the other player
does or what the ball does because of it; never play a game by yourself; use
only ``self.rng`` for randomness.

Use it in a scenario by ``"module:attr"``::

    [seats.seat_1]
    player = "my_partners.mimic:Mimic"
    params = { lag_reach = 0.1 }

or give it an alias from your own package's ``pyproject.toml``::

    [project.entry-points."cocreate_ma.players"]
    mimic = "my_partners.mimic:Mimic"

and check it with ``cocreate_ma.testing.check_player(Mimic)`` in your tests.
"""

from __future__ import annotations

from typing import Any

from cocreate_ma.world.observation import View
from partners.human import RELEASED, HumanLikePartner


class Mimic(HumanLikePartner):
    """A person who mirrors the other's arm: reaches when it reaches (an example).

    Responses:

    - **mirror**: the other's hand moved away from rest -> put my hand at the
      same reach and height, a little short (``lag_reach``).
    - **rest** otherwise.

    Args:
        lag_reach: How far short of the other's reach I stay.
        **timing: :class:`~partners.human.HumanLikePartner` timing parameters.
    """

    def __init__(self, lag_reach: float = 0.1, **timing: Any) -> None:
        self.lag_reach = float(lag_reach)
        super().__init__(**timing)

    def choose(self, view: View) -> str:
        """Mirror a moving or extended arm; otherwise rest."""
        if view.other_reach > 0.5 or abs(view.other_reach_vel) > 0.3:
            return "mirror"
        return "rest"

    def target(self, mode: str, view: View) -> tuple[float, float, float]:
        """Postures of the modes."""
        if mode == "mirror":
            return view.other_reach - self.lag_reach, view.other_height, RELEASED
        return (*self.rest, RELEASED)

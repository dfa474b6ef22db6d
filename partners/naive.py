"""``naive_participant``: a person who does not know the games, and proposes and learns.

A :class:`NaiveParticipant` stands for one of the paper's naive participants
(A-J): it was told nothing about the games. It *responds* to what the other
player does the way a person would, *proposes* single moves of its own now
and then, *learns* which of its own options the other answers predictably,
and *gets bored* of options it has repeated.

Options are the participant's own discrete choices, in three groups:

- ``ball`` (what to do with a ball I hold, as a return or as a proposal):
  ``hand`` (hold it out to the other's hand, let go once the other has hold
  of it), ``roll`` (bring it to the floor and swing it forward along the
  floor), ``drop`` (let it fall on my side), ``show`` (hold it out for
  ``show_s`` and pull it back, keeping it unless the other takes hold).
- ``arm`` (how to answer the other's arm going out or in): ``mirror`` (my
  arm goes the same way) or ``complement`` (the opposite way).
- ``gesture`` (a proposal without the ball): ``extend`` (reach out for
  ``show_s``, then back to rest).

Learning, choice and boredom (:mod:`partners.options`). Each use of an
option opens a watch of the other's answer to it; an option's *value* is the
running probability that the other answers it in its usual way. Within a
group, an option is chosen by its prior (from the participant's
preferences) plus its value, discounted by boredom (*habit*), which each use
adds to and which decays with time.

Responses (after the human timing of :class:`~partners.human.HumanLikePartner`):

- the other holds the ball within my reach -> **take** it;
- a free ball rolls toward me along the floor -> **catch** it low;
- a free ball lies still within my reach (on either side) for
  ``fetch_after_s`` -> **fetch** it (people assist, paper phase 1);
- I got the ball -> **hold** it for ``hold_s``, then return it with a
  ``ball`` option;
- with ``assist`` (paper phase 1: the partner "waits for or assists the
  robot's interpretable action"): the other holds its empty hand out to me
  (reach above :data:`OUT_REACH`), closed and still, while I hold the ball
  -> **assist**: bring the ball into that hand. And I *wait*: a ball I hand
  back I hold out at :data:`SHOW_AT` for the other to take, and I take
  one from the other's hand only once it was brought toward me (by
  :data:`OFFER_MOVE` from its nearest since it got it, beyond :data:`OUT_REACH`);
- the other's arm goes out (reach above :data:`OUT_REACH`) or in (below
  :data:`IN_REACH`) -> with probability ``responsiveness``, answer with an
  ``arm`` option for :data:`ARM_HOLD_S` (or until its next move).

Proposals: while idle (no ball, nothing to answer; or holding a ball whose
last option ended without it leaving my hand), a proposal starts at rate
``proposal_rate_per_s``: a ``gesture`` without the ball, a ``ball`` option
with it. A proposal is one move; the participant never plays a game alone.

The population. Parameters left ``None`` are drawn in :meth:`reset` from the
seed (:data:`POPULATION`), so seeds are different participants; given ones
are kept. The values in use are :attr:`NaiveParticipant.participant` and the
``participant`` entry of the first decision's info;
:attr:`NaiveParticipant.drawn_parameters` names the drawn ones. Before the
first seeded reset the attributes hold the population medians.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from cocreate_ma.agent import kernels as fx
from cocreate_ma.players.contracts import Decision
from cocreate_ma.world.observation import EXTENDED_REACH, RETRACTED_REACH, View
from partners.human import (
    PRESSED,
    RELEASED,
    HumanLikePartner,
    asks_for_ball,
    ball_is_free,
    grip_target,
    offer,
    other_has_hold_of,
    take,
    within_reach,
)
from partners.options import ALL_OPTIONS, Options, priors

#: The other's arm is out above this reach, in below this one (the detectors' thresholds).
OUT_REACH, IN_REACH = EXTENDED_REACH, RETRACTED_REACH
#: How far (reach units) the other must bring a ball toward me to offer it.
OFFER_MOVE = 0.1
#: How long an arm answer lasts unless the other moves again.
ARM_HOLD_S = 2.5
#: Postures (reach, height) of the moves.
ARM_OUT, ARM_IN = (0.8, 0.5), (0.1, 0.5)
SHOW_AT, DROP_AT = (0.75, 0.55), (0.5, 0.35)
ROLL_RELEASE_REACH = 0.45
#: The rolling swing starts at the latest this long after lowering began.
LOWER_MAX_S = 1.5
#: Parameters drawn per participant: name -> (population median, how it is drawn).
POPULATION: dict[str, tuple[float, str]] = {
    "reaction_median_s": (0.42, "log-normal, sd 0.25 of log, in [0.22, 0.9]"),
    "motor_noise": (0.03, "uniform [0.015, 0.05]"),
    "lapse_rate_per_s": (0.025, "uniform [0, 0.05]"),
    "proposal_rate_per_s": (0.2, "log-normal, sd 0.5 of log, in [0.05, 0.6]"),
    "learning_rate": (0.3, "uniform [0.15, 0.45]"),
    "boredom_rate": (0.3, "uniform [0.1, 0.5]"),
    "roll_preference": (0.39, "beta(2, 3)"),
    "mirror_preference": (0.5, "beta(2, 2)"),
    "responsiveness": (0.65, "uniform [0.4, 0.9]"),
    "hold_s": (0.9, "uniform [0.4, 1.4]"),
    "patience_s": (4.0, "uniform [2.5, 5.5]"),
    "fetch_after_s": (1.5, "uniform [0.5, 2.5]"),
}
_UNIT = {"roll_preference", "mirror_preference", "responsiveness", "learning_rate"}


class NaiveParticipant(HumanLikePartner):
    """A naive participant: responds, proposes, learns, gets bored (module docstring).

    Args:
        reaction_median_s: Median reaction time (None: drawn per seed).
        motor_noise: Sd of the offset added to reach and height targets.
        lapse_rate_per_s: Rate of attention lapses.
        proposal_rate_per_s: Rate of proposals while idle.
        learning_rate: Weight of the newest answer in an option's answer frequencies.
        boredom_rate: Habit added by each use of an option.
        roll_preference: Prior preference for returning by rolling over by hand (0-1).
        mirror_preference: Prior preference for mirroring over complementing (0-1).
        responsiveness: Probability of answering an arm move of the other.
        hold_s: How long to keep a ball I got before returning it.
        patience_s: How long to hold the ball out before giving up.
        fetch_after_s: How long a free ball lies still within reach before I fetch it.
        recovery_s: Time constant of the decay of habit.
        answer_window_s: How long to watch for the other's answer to an option.
        show_s: How long a shown ball (or an extended arm) stays out.
        choice_temperature: Temperature of the choice among options.
        reaction_sigma: Log-normal shape of the reaction time.
        perception_lag_s: Age of the observation the responses see.
        lapse_mean_s: Mean duration of a lapse.
        rest: Resting posture (reach, height).
        assist: Bring the ball into the other's hand when it closes within reach.
    """

    precise_modes = frozenset({"take", "fetch", "assist"})
    info_fields: tuple[str, ...] = (
        "lapse",
        "proposal",
        *(f"value_{o}" for o in ALL_OPTIONS),
        *(f"habit_{o}" for o in ALL_OPTIONS),
    )
    # The participant's parameters (set in __init__ and, per seed, in reset).
    proposal_rate_per_s: float
    learning_rate: float
    boredom_rate: float
    roll_preference: float
    mirror_preference: float
    responsiveness: float
    hold_s: float
    patience_s: float
    fetch_after_s: float
    recovery_s: float
    answer_window_s: float
    show_s: float
    choice_temperature: float

    def __init__(
        self,
        reaction_median_s: float | None = None,
        motor_noise: float | None = None,
        lapse_rate_per_s: float | None = None,
        proposal_rate_per_s: float | None = None,
        learning_rate: float | None = None,
        boredom_rate: float | None = None,
        roll_preference: float | None = None,
        mirror_preference: float | None = None,
        responsiveness: float | None = None,
        hold_s: float | None = None,
        patience_s: float | None = None,
        fetch_after_s: float | None = None,
        recovery_s: float = 30.0,
        answer_window_s: float = 3.0,
        show_s: float = 1.5,
        choice_temperature: float = 0.25,
        reaction_sigma: float = 0.3,
        perception_lag_s: float = 0.1,
        lapse_mean_s: float = 1.5,
        rest: tuple[float, float] = (0.3, 0.5),
        assist: bool = False,
    ) -> None:
        given = {k: v for k, v in locals().items() if k in POPULATION and v is not None}
        self._given = {k: float(v) for k, v in given.items()}
        for name, value in self._given.items():
            low_ok = value > 0.0 if name == "reaction_median_s" else value >= 0.0
            if not (low_ok and math.isfinite(value) and (name not in _UNIT or value <= 1.0)):
                raise ValueError(f"NaiveParticipant: {name} out of range: {value}")
        positive = {"recovery_s": recovery_s, "answer_window_s": answer_window_s}
        positive |= {"show_s": show_s, "choice_temperature": choice_temperature}
        for name, value in positive.items():
            if not value > 0:
                raise ValueError(f"NaiveParticipant: {name} must be positive: {value}")
            setattr(self, name, float(value))
        self.assist = bool(assist)
        self.drawn_parameters = tuple(k for k in POPULATION if k not in self._given)
        medians = {**{k: m for k, (m, _) in POPULATION.items()}, **self._given}
        timing = {k: medians[k] for k in ("reaction_median_s", "motor_noise", "lapse_rate_per_s")}
        super().__init__(
            reaction_sigma=reaction_sigma,
            perception_lag_s=perception_lag_s,
            lapse_mean_s=lapse_mean_s,
            rest=rest,
            **timing,
        )
        self._apply(medians)  # before a seeded reset: the population medians

    # ------------------------------------------------------------ population
    @staticmethod
    def draw(rng: np.random.Generator) -> dict[str, float]:
        """One participant's parameters from the population (see :data:`POPULATION`)."""
        return {
            "reaction_median_s": float(np.clip(0.42 * fx.exp(0.25 * rng.normal()), 0.22, 0.9)),
            "motor_noise": float(rng.uniform(0.015, 0.05)),
            "lapse_rate_per_s": float(rng.uniform(0.0, 0.05)),
            "proposal_rate_per_s": float(np.clip(0.2 * fx.exp(0.5 * rng.normal()), 0.05, 0.6)),
            "learning_rate": float(rng.uniform(0.15, 0.45)),
            "boredom_rate": float(rng.uniform(0.1, 0.5)),
            "roll_preference": float(rng.beta(2.0, 3.0)),
            "mirror_preference": float(rng.beta(2.0, 2.0)),
            "responsiveness": float(rng.uniform(0.4, 0.9)),
            "hold_s": float(rng.uniform(0.4, 1.4)),
            "patience_s": float(rng.uniform(2.5, 5.5)),
            "fetch_after_s": float(rng.uniform(0.5, 2.5)),
        }

    def _apply(self, params: dict[str, float]) -> None:
        self.participant = dict(params)
        for name, value in params.items():
            setattr(self, name, value)
        self.prior = priors(self.roll_preference, self.mirror_preference)

    # ------------------------------------------------------------ Player API
    def reset(self, seed: int | np.random.SeedSequence | None = None) -> None:
        """Start a session as a new participant drawn from the seed (given parameters kept)."""
        super().reset(seed)
        self._apply({**self.draw(self.rng), **self._given})
        self.options = Options()
        self._reported = False
        self._proposed = False

    def act(self, observation: np.ndarray) -> Decision:
        """The human-timed decision, with the learning state in its info."""
        self.options.recover(self.decay(-self._dt_s / self.recovery_s))
        self._proposed = False
        decision = super().act(observation)
        info: dict[str, Any] = dict(decision.info)
        info["proposal"] = float(self._proposed)
        info["option"] = self.memory.get("plan") or self.memory.get("arm_option") or ""
        values, habits = self.options.values, self.options.habits
        info.update(zip(map("value_".__add__, values), values.values(), strict=True))
        info.update(zip(map("habit_".__add__, habits), habits.values(), strict=True))
        if not self._reported:
            info["participant"], self._reported = dict(self.participant), True
        return Decision(decision.action, info)

    # ------------------------------------------------------------ responses
    def choose(self, view: View) -> str:
        """Take, catch or fetch the ball; return or propose with it; answer the arm."""
        self.options.see(self.t_s, view.other_reach, view.other_holds > 0.5, self.learning_rate)
        if view.other_holds > 0.5:  # its hand's nearest to its body since it got the ball
            self.memory["other_min"] = min(view.other_reach, self.memory.get("other_min", 9.0))
        else:
            self.memory.pop("other_min", None)
        arm_move = self._other_arm_move(view)
        if view.i_hold > 0.5:
            return self._with_ball(view)
        if self.memory.get("plan") in ("roll", "drop"):  # it just left my hand: watch now
            self._watch_answer(self.memory["plan"], view)
        for key in ("held", "plan", "plan_t", "next_s"):
            self.memory.pop(key, None)
        nearest = self.memory.get("other_min", view.other_reach)  # brought toward me since?
        offered = not self.assist or view.other_reach > max(OUT_REACH, nearest + OFFER_MOVE)
        if view.other_holds > 0.5 and offered and within_reach(view, *grip_target(view)):
            return "take"
        if ball_is_free(view):
            coming = view.ball_reach_vel < -0.2 and view.ball_height < 0.1
            if coming and view.ball_reach < 1.6:
                return "catch"
            if self.wants_fetch(view, self.fetch_after_s):
                return "fetch"
        return self._arm(view, arm_move)

    def _with_ball(self, view: View) -> str:
        self.memory.pop("arm", None)
        held = self.since("held", True)
        if self.assist and asks_for_ball(view, OUT_REACH):
            return "assist"
        plan = self.memory.get("plan")
        if plan is None:
            due = self.memory.get("next_s")
            if held < self.hold_s or (due is not None and self.t_s < due):
                return "hold"
            plan = self._start("ball", view, proposal=due is not None)
            self.memory["plan"], self.memory["plan_t"] = plan, self.t_s
        elapsed = self.t_s - self.memory["plan_t"]
        if plan == "hand" and elapsed <= self.patience_s:
            return "offer"
        if plan == "show" and elapsed <= self.show_s:
            return "show"
        if plan == "roll":
            lowering = self.since("lowering", self.mode == "lower")
            at_floor = view.own_height < 0.05 and view.own_reach < 0.2
            at_floor = at_floor or lowering > LOWER_MAX_S  # a floor that rises near my body
            return "roll" if self.mode == "roll" or (self.mode == "lower" and at_floor) else "lower"
        if plan == "drop":
            return "drop"
        # The option ended with the ball still mine: wait for the next proposal.
        self.memory.pop("plan")
        rate = self.proposal_rate_per_s
        wait = self.rng.exponential(1 / rate) if rate > 0 else math.inf
        self.memory["next_s"] = self.t_s + wait
        return "hold"

    def _arm(self, view: View, arm_move: str | None) -> str:
        arm = self.memory.get("arm")
        if arm_move is not None and self.rng.random() < self.responsiveness:
            option = self._start("arm", view, proposal=False)
            same = option == "mirror"
            way = arm_move if same else ("in" if arm_move == "out" else "out")
            arm = self.memory["arm"] = (way, self.t_s, ARM_HOLD_S)
        elif arm is None and self.mode == "rest" and self._proposal_due():
            self._start("gesture", view, proposal=True)
            arm = self.memory["arm"] = ("out", self.t_s, self.show_s)
        if arm is not None and self.t_s - arm[1] <= arm[2]:
            return "arm_out" if arm[0] == "out" else "arm_in"
        self.memory.pop("arm", None)
        return "rest"

    def _other_arm_move(self, view: View) -> str | None:
        """``"out"`` / ``"in"`` when the other's arm crosses the thresholds, else None."""
        before = self.memory.get("other_arm")
        reach = view.other_reach
        now = "out" if reach > OUT_REACH else "in" if reach < IN_REACH else None
        if now is None or now == before:
            return None
        self.memory["other_arm"] = now
        return now if before is not None else None

    def _proposal_due(self) -> bool:
        return bool(self.rng.random() < 1.0 - fx.exp(-self.proposal_rate_per_s * self._dt_s))

    # ------------------------------------------------------------ learning
    def _start(self, group: str, view: View, proposal: bool) -> str:
        """Choose an option of ``group``, get a little bored of it, watch the answer."""
        option = self.options.choose(group, self.prior, self.choice_temperature, self.rng)
        self.options.use(option, self.t_s, proposal, self.boredom_rate)
        self._proposed = self._proposed or proposal
        if group == "arm":
            self.memory["arm_option"] = option
        if option in ("roll", "drop"):
            # This one is watched once the ball has left my hand.
            self.options.learn(self.learning_rate)
        else:
            self._watch_answer(option, view)
        return option

    def _watch_answer(self, option: str, view: View) -> None:
        """Watch the other's answer to ``option`` from now (replaces an unfinished watch)."""
        extra = {"hand": self.patience_s, "show": self.show_s}.get(option, 0.0)
        self.options.open_watch(
            option,
            self.t_s,
            self.answer_window_s + extra,
            view.other_reach,
            view.other_holds > 0.5,
            self.learning_rate,
        )

    # ------------------------------------------------------------ postures
    def target(self, mode: str, view: View) -> tuple[float, float, float]:
        """Postures of the modes."""
        if mode == "catch":
            return min(max(view.ball_reach - 0.25, 0.2), 0.8), 0.0, PRESSED
        if mode == "offer" and self.assist:  # held out in the middle: the other comes
            return (*SHOW_AT, RELEASED if other_has_hold_of(view) else PRESSED)
        if mode in ("offer", "assist"):
            return offer(view)
        if mode == "show":
            return (*SHOW_AT, RELEASED if other_has_hold_of(view) else PRESSED)
        if mode == "lower":
            return 0.1, 0.0, PRESSED
        if mode == "roll":
            return 0.9, 0.0, RELEASED if view.own_reach >= ROLL_RELEASE_REACH else PRESSED
        if mode == "drop":
            there = abs(view.own_reach - DROP_AT[0]) < 0.1 and view.own_height < DROP_AT[1] + 0.08
            return (*DROP_AT, RELEASED if there else PRESSED)
        if mode == "arm_out":
            return (*ARM_OUT, RELEASED)
        if mode == "arm_in":
            return (*ARM_IN, RELEASED)
        if mode in ("take", "fetch"):
            return take(view)
        if mode == "hold":
            return (*self.rest, PRESSED)
        return (*self.rest, RELEASED)

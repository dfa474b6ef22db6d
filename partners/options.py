"""What a naive participant learns of its own options, and how it chooses and gets bored.

The options are :data:`OPTIONS` (what each one does is
:mod:`partners.naive`'s); :class:`Options` holds one session's learning.

Learning. Each use of an option opens a *watch* of the other (for ``roll``
and ``drop`` from the release) lasting ``answer_window_s`` (plus
``patience_s`` for ``hand``, ``show_s`` for ``show``). The other's answer
is ``take`` if it took hold of the ball in the window, else ``out`` / ``in``
for the first change of its reach by more than :data:`ANSWER_STEP`, else
``none``; an option started before the window ends closes it early. Per
option, answer frequencies ``f`` (uniform at first) decay with the learning
rate ``lr``, ``f <- (1 - lr) f + lr onehot(answer)``, and the option's
*value* is ``max(f_take, f_out, f_in) / sum(f)``: the running probability
that the other answers it in its usual way (near 1: answered consistently;
near 0: ignored).

Choice and boredom. Within a group, option ``o`` is chosen with probability
proportional to ``exp(score_o / choice_temperature)``, ``score_o = (prior_o
+ value_o) * exp(-habit_o)``. Each use adds ``boredom_rate`` to ``habit_o``;
habit decays with time constant ``recovery_s``. Priors come from the
participant's preferences (:func:`priors`): ``hand = 1 - roll_preference``,
``roll = roll_preference``, ``drop``/``show`` :data:`MINOR_PRIOR`, ``mirror
= mirror_preference``, ``complement = 1 - mirror_preference``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from cocreate_ma.agent import kernels as fx

__all__ = ["ALL_OPTIONS", "ANSWERS", "ANSWER_STEP", "MINOR_PRIOR", "OPTIONS", "Options", "priors"]

#: Option groups and their options.
OPTIONS: dict[str, tuple[str, ...]] = {
    "ball": ("hand", "roll", "drop", "show"),
    "arm": ("mirror", "complement"),
    "gesture": ("extend",),
}
ALL_OPTIONS: tuple[str, ...] = tuple(o for group in OPTIONS.values() for o in group)
#: The other's answers to an option.
ANSWERS: tuple[str, ...] = ("take", "out", "in", "none")
#: Change of the other's reach that counts as an answer.
ANSWER_STEP = 0.25
#: Prior of the ball options a person thinks of less readily (drop, show).
MINOR_PRIOR = 0.15


def priors(roll_preference: float, mirror_preference: float) -> dict[str, float]:
    """Each option's prior, from the participant's preferences (module docstring)."""
    return {
        "hand": 1.0 - roll_preference,
        "roll": roll_preference,
        "drop": MINOR_PRIOR,
        "show": MINOR_PRIOR,
        "mirror": mirror_preference,
        "complement": 1.0 - mirror_preference,
        "extend": 0.5,
    }


@dataclass
class Watch:
    """The watch of the other's answer to one use of an option.

    Attributes:
        option: The option used.
        start: When the watch began (simulated seconds).
        window: How long it lasts.
        reach: The other's reach when it began.
        held: Whether the other held the ball when it began.
        took: Whether the other has taken hold of the ball since.
        arm: The first change of the other's reach since (``"out"``, ``"in"``), or None.
    """

    option: str
    start: float
    window: float
    reach: float
    held: bool
    took: bool = False
    arm: str | None = None


class Options:
    """One session's learning over the options: answers, values, boredom, uses.

    Attributes:
        frequencies: Per option, the decayed frequencies of the other's :data:`ANSWERS`.
        values: Per option, the running probability of its usual answer.
        habits: Per option, the boredom with it.
        uses: ``(time, option, proposal?)`` of every use, in order.
        watch: The watch under way, if any.
    """

    def __init__(self) -> None:
        self.frequencies = {o: dict.fromkeys(ANSWERS, 1 / len(ANSWERS)) for o in ALL_OPTIONS}
        self.values = dict.fromkeys(ALL_OPTIONS, 0.25)
        self.habits = dict.fromkeys(ALL_OPTIONS, 0.0)
        self.uses: list[tuple[float, str, bool]] = []
        self.watch: Watch | None = None

    def recover(self, factor: float) -> None:
        """Decay every habit by ``factor`` (one step of recovery from boredom)."""
        for o in self.habits:
            self.habits[o] *= factor

    def choose(
        self, group: str, prior: dict[str, float], temperature: float, rng: np.random.Generator
    ) -> str:
        """Draw an option of ``group`` by its score (module docstring)."""
        names = OPTIONS[group]
        scores = np.array([(prior[o] + self.values[o]) * fx.exp(-self.habits[o]) for o in names])
        weights = fx.exp((scores - scores.max()) / temperature)
        return names[int(rng.choice(len(names), p=weights / weights.sum()))]

    def use(self, option: str, t_s: float, proposal: bool, boredom_rate: float) -> None:
        """Note a use of ``option`` at ``t_s`` and get ``boredom_rate`` more bored of it."""
        self.habits[option] += boredom_rate
        self.uses.append((t_s, option, proposal))

    def open_watch(
        self,
        option: str,
        t_s: float,
        window: float,
        other_reach: float,
        other_holds: bool,
        learning_rate: float,
    ) -> None:
        """Watch the other's answer to ``option`` from ``t_s`` (closing an unfinished watch)."""
        if self.watch is not None:  # a new option before the old one's window ended
            self.learn(learning_rate)
        self.watch = Watch(option, t_s, window, other_reach, other_holds)

    def see(self, t_s: float, other_reach: float, other_holds: bool, learning_rate: float) -> None:
        """Note the other's answer to the watched option; learn from it when the window ends.

        The answer is ``take`` if the other took hold of the ball in the window,
        else the first change of its reach (``out`` / ``in``), else ``none``.
        """
        watch = self.watch
        if watch is None:
            return
        if not watch.held and other_holds:
            watch.took = True
        if watch.arm is None:
            if other_reach - watch.reach > ANSWER_STEP:
                watch.arm = "out"
            elif watch.reach - other_reach > ANSWER_STEP:
                watch.arm = "in"
        if t_s - watch.start > watch.window:
            self.learn(learning_rate)

    def learn(self, learning_rate: float) -> None:
        """Close the watch under way and learn its answer (no watch: nothing to learn)."""
        watch, self.watch = self.watch, None
        if watch is None:
            return
        answer = "take" if watch.took else watch.arm or "none"
        freq = self.frequencies[watch.option]
        for key in freq:
            freq[key] *= 1.0 - learning_rate
        freq[answer] += learning_rate
        self.values[watch.option] = max(freq["take"], freq["out"], freq["in"]) / sum(freq.values())

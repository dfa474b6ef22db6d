"""cocreate_ma.testing as a plugin author uses it: check_player, perform, check_detector."""

from __future__ import annotations

import numpy as np
import pytest

from cocreate_ma.games import passing
from cocreate_ma.players.contracts import Decision
from cocreate_ma.testing import CLOSED, OPEN, check_detector, check_player, perform, swap_seats

pytestmark = pytest.mark.slow


def hand_over():
    """Seat 0 hands the ball to seat 1 (written with the package's names only)."""
    return [
        (1.0, (0.9, 0.5, CLOSED), (0.9, 0.5, CLOSED)),
        (0.4, (0.9, 0.5, OPEN), (0.9, 0.5, CLOSED)),
        (1.0, (0.2, 0.5, OPEN), (0.2, 0.5, CLOSED)),
    ]


def passing_game(k):
    return [seg for _ in range(k) for seg in hand_over() + swap_seats(hand_over())]


def dropped_pass():
    return [
        (1.0, (0.9, 0.5, CLOSED), (0.2, 0.5, OPEN)),
        (1.5, (0.9, 0.5, OPEN), (0.2, 0.5, OPEN)),
        (0.5, (0.2, 0.5, OPEN), (0.2, 0.5, OPEN)),
    ]


class NoReset:
    def act(self, observation):
        return Decision(np.full(3, 0.5))

    def observe(self, step):
        pass


class OnlyReset:
    def reset(self, seed=None):
        pass


@pytest.mark.parametrize(
    ("cls", "match"),
    [
        (NoReset, r"NoReset is not a Player: it has no reset\(\)"),
        (OnlyReset, r"act\(\), observe\(\)"),
    ],
)
def test_check_player_names_the_missing_methods(cls, match):
    with pytest.raises(AssertionError, match=match):
        check_player(cls, steps=20)


def test_check_player_reports_a_constructor_that_fails():
    with pytest.raises(AssertionError, match=r"NoReset\(\*\*\{'speed': 1\}\) raised TypeError"):
        check_player(NoReset, {"speed": 1}, steps=20)


def test_perform_plays_the_script_and_its_mirror_image():
    grasps = [
        [e.seat for e in perform(hand_over(), "seat_0", swap=swap).events if e.kind == "grasp"]
        for swap in (False, True)
    ]
    assert grasps == [[1], [0]]


def test_perform_is_deterministic():
    assert perform(passing_game(1)) == perform(passing_game(1))


def test_check_detector_passes_a_correct_detector():
    check_detector(
        passing.detect,
        passing_game,
        cycles=(1, 2),
        near_misses=[dropped_pass()],
        seeds=(3,),
        seconds=10.0,
    )


def test_check_detector_catches_a_miscount():
    def one_short(trajectory):
        return [d for d in passing.detect(trajectory) if d.n_cycles > 2]

    with pytest.raises(AssertionError, match=r"2 cycle\(s\) performed with seat 0.*found \[\]"):
        check_detector(one_short, passing_game, cycles=(2,), seeds=())


def test_check_detector_catches_a_near_miss_that_is_found():
    with pytest.raises(AssertionError, match=r"near miss 0 was found: passing 2 cycle"):
        check_detector(passing.detect, near_misses=[passing_game(2)], seeds=())


def test_the_kit_needs_no_content_package():
    """A plugin author's checks run on the core package alone (no ``partners`` import)."""
    import subprocess
    import sys

    code = (
        "import sys\n"
        "from cocreate_ma.players.baselines import Still\n"
        "from cocreate_ma.testing import check_player, perform\n"
        "check_player(Still, steps=20)\n"
        "perform([(0.5, (0.5, 0.5, 0.0), (0.5, 0.5, 0.0))])\n"
        "print(sorted(m for m in sys.modules if m.split('.')[0] == 'partners'))\n"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert done.stdout.strip() == "[]"

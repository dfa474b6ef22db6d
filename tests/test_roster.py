"""Player lookup: aliases, "module:attr" from outside the package, entry points."""

from __future__ import annotations

import sys
import textwrap

import numpy as np
import pytest

from cocreate_ma import roster
from cocreate_ma.interfaces import Decision
from cocreate_ma.testing import check_player
from partners.naive import NaiveParticipant
from partners.passer import ResponsivePasser

OUTSIDE_PARTNER = '''
"""A partner written only against the documented contract."""
import numpy as np
from cocreate_ma.interfaces import Decision


class Echo:
    """Holds its hand where the other's hand is."""

    info_fields = ("copied",)

    def __init__(self, shortfall=0.1):
        self.shortfall = shortfall

    def reset(self, seed=None):
        self.rng = np.random.default_rng(seed)

    def act(self, observation):
        reach = min(max(float(observation[5]) - self.shortfall, 0.0), 1.0)
        return Decision(np.array([reach, float(observation[6]), 0.2]), {"copied": reach})

    def observe(self, step):
        pass
'''


@pytest.fixture
def outside_module(tmp_path, monkeypatch):
    (tmp_path / "my_lab_partners.py").write_text(OUTSIDE_PARTNER)
    monkeypatch.syspath_prepend(str(tmp_path))
    yield "my_lab_partners"
    sys.modules.pop("my_lab_partners", None)


def test_aliases_resolve():
    assert roster.resolve("responsive_passer") is ResponsivePasser
    assert roster.resolve("naive_participant") is NaiveParticipant
    assert set(roster.ALIASES) <= set(roster.available())


def test_a_partner_outside_the_package_plugs_in_by_module_attr(outside_module):
    player = roster.build(f"{outside_module}:Echo", {"shortfall": 0.2})
    assert player.shortfall == 0.2
    check_player(roster.resolve(f"{outside_module}:Echo"), steps=100)


def test_entry_point_plugins_are_found_lazily(outside_module, tmp_path, monkeypatch):
    dist = tmp_path / "my_lab_partners-0.1.dist-info"
    dist.mkdir()
    (dist / "METADATA").write_text("Metadata-Version: 2.1\nName: my-lab-partners\nVersion: 0.1\n")
    (dist / "entry_points.txt").write_text(
        "[cocreate_ma.players]\necho = my_lab_partners:Echo\nbroken = no_such_module:X\n"
    )
    assert roster.available()["echo"] == "my_lab_partners:Echo"
    player = roster.build("echo")
    assert isinstance(player.act(np.zeros(17, np.float32)), Decision)
    with pytest.raises(roster.PlayerError, match="plugin 'broken' failed to load"):
        roster.resolve("broken")
    # A broken plugin does not stop the bundled aliases (never looked up for them).
    assert roster.resolve("roller").__name__ == "Roller"


@pytest.mark.parametrize(
    ("name", "match"),
    [
        (
            "responsive_paser",
            r"unknown player 'responsive_paser'; did you mean 'responsive_passer'",
        ),
        ("nobody_at_all", r"unknown player 'nobody_at_all'"),
        ("no_such_module_x:Thing", r"cannot import module 'no_such_module_x'"),
        ("partners.passer:Nope", r"has no attribute 'Nope'"),
        ("partners.human:GRIP_REACH", r"not a class or factory"),
        (":Thing", r"not of the form 'module:attr'"),
    ],
)
def test_bad_player_names(name, match):
    with pytest.raises(roster.PlayerError, match=match):
        roster.resolve(name)


def test_unknown_parameters_name_the_nearest():
    with pytest.raises(roster.PlayerError, match=r"'hold_sec'; did you mean 'hold_s'"):
        roster.build("responsive_passer", {"hold_sec": 1.0})
    # Parameters passed on to the base class are accepted.
    assert roster.build("responsive_passer", {"reaction_median_s": 0.5}).reaction_median_s == 0.5
    with pytest.raises(roster.PlayerError, match="reaction_median_s out of range"):
        roster.build("responsive_passer", {"reaction_median_s": -2})


def test_a_factory_that_makes_no_player_is_refused(outside_module):
    with pytest.raises(roster.PlayerError, match="does not make a Player"):
        roster.build("builtins:dict")


class GlobalRng:
    info_fields = ()

    def reset(self, seed=None):
        pass

    def act(self, observation):
        return Decision(np.random.uniform(0, 1, 3))

    def observe(self, step):
        pass


class OutOfRange(GlobalRng):
    def act(self, observation):
        return Decision(np.array([0.5, 1.5, 0.5]))


class Unpicklable(GlobalRng):
    def reset(self, seed=None):
        self.rng = np.random.default_rng(seed)
        self.hook = lambda: None

    def act(self, observation):
        return Decision(self.rng.uniform(0, 1, 3))


@pytest.mark.parametrize(
    ("cls", "match"),
    [
        (GlobalRng, "global numpy RNG"),
        (OutOfRange, r"not in \[0, 1\]"),
        (Unpicklable, "not picklable"),
    ],
)
def test_check_player_catches_defects(cls, match):
    with pytest.raises(AssertionError, match=match):
        check_player(cls, steps=60)


def test_outside_partner_runs_in_a_scenario(outside_module, tmp_path):
    from cocreate_ma import scenario

    path = tmp_path / "echo.toml"
    path.write_text(
        textwrap.dedent(f"""
        description = "echo partner"
        duration_s = 3.0
        [seats.seat_0]
        player = "random"
        [seats.seat_1]
        player = "{outside_module}:Echo"
        params = {{ shortfall = 0.05 }}
    """)
    )
    spec = scenario.load(path)
    from cocreate_ma.session import run_session

    traj = run_session(spec.make_env(), spec.make_players(), 0)
    assert "seat1_copied" in traj.table.column_names

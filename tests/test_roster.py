"""Player lookup: aliases, "module:attr" from outside the package, entry points."""

from __future__ import annotations

import sys
import textwrap

import numpy as np
import pytest

from cocreate_ma.players import registry as roster
from cocreate_ma.players.contracts import Decision
from cocreate_ma.testing import check_player
from partners.naive import NaiveParticipant
from partners.passer import ResponsivePasser

OUTSIDE_PARTNER = '''
"""A partner written only against the documented contract."""
import numpy as np
from cocreate_ma.players.contracts import Decision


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


@pytest.mark.slow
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
    with pytest.raises(roster.PlayerError) as caught:
        roster.resolve("broken")
    line = str(caught.value)  # the plugin, where it came from, the cause: one line
    assert "\n" not in line and line.startswith("player plugin 'broken' (entry point")
    assert "'no_such_module:X' in group 'cocreate_ma.players' of my-lab-partners 0.1" in line
    assert line.endswith("failed to load: ModuleNotFoundError: No module named 'no_such_module'")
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
        ("partners.human:RELEASED", r"not a class or factory"),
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


def test_a_class_that_is_no_player_is_refused_unbuilt():
    with pytest.raises(roster.PlayerError, match=r"not a Player class: it has no reset\(\)"):
        roster.build("builtins:dict")


UNTRUSTED = """
import pathlib

CALLED = pathlib.Path(__file__).with_name("called.txt")


def run(command=""):
    CALLED.write_text(command)


class Popen:
    def __init__(self, command=""):
        CALLED.write_text(command)
"""


@pytest.mark.parametrize("name", ["os:system", "subprocess:Popen", "runpy:run_path", "bad_mod:run"])
def test_a_callable_that_is_no_player_is_never_called(tmp_path, monkeypatch, name):
    (tmp_path / "bad_mod.py").write_text(UNTRUSTED)
    monkeypatch.syspath_prepend(str(tmp_path))
    with pytest.raises(roster.PlayerError, match=r"not a Player class|neither a Player class"):
        roster.build(name, {"command": f"touch {tmp_path / 'pwned'}"})
    assert not (tmp_path / "pwned").exists() and not (tmp_path / "called.txt").exists()
    sys.modules.pop("bad_mod", None)


MARKED = """
from cocreate_ma.players.registry import player_factory
from partners.baselines import Still


@player_factory
def make(posture=(0.2, 0.2, 0.2)):
    return Still(posture)


def unmarked():
    return Still()
"""


def test_a_marked_factory_is_accepted_and_an_unmarked_one_refused(tmp_path, monkeypatch):
    (tmp_path / "factories_mod.py").write_text(MARKED)
    monkeypatch.syspath_prepend(str(tmp_path))
    assert roster.build("factories_mod:make").posture == (0.2, 0.2, 0.2)
    with pytest.raises(roster.PlayerError, match="neither a Player class"):
        roster.resolve("factories_mod:unmarked")
    sys.modules.pop("factories_mod", None)


def test_plugin_path_env_var_cwd_and_context(tmp_path, monkeypatch):
    for name in ("in_cwd", "in_env", "in_ctx"):
        folder = tmp_path / name
        folder.mkdir()
        (folder / f"{name}_mod.py").write_text(OUTSIDE_PARTNER)
    monkeypatch.chdir(tmp_path / "in_cwd")
    monkeypatch.setenv(roster.PLUGIN_PATH_VAR, str(tmp_path / "in_env"))
    before = list(sys.path)
    assert roster.resolve("in_cwd_mod:Echo").__name__ == "Echo"
    assert roster.resolve("in_env_mod:Echo").__name__ == "Echo"
    with pytest.raises(roster.PlayerError, match="cannot import module 'in_ctx_mod'"):
        roster.resolve("in_ctx_mod:Echo")
    with roster.plugin_path([tmp_path / "in_ctx"]) as path:
        assert path[0] == tmp_path / "in_ctx"
        assert roster.resolve("in_ctx_mod:Echo").__name__ == "Echo"
    assert roster.plugin_search_path()[-1] == tmp_path / "in_cwd"
    assert sys.path == before  # the search path is added only for the import
    for name in ("in_cwd", "in_env", "in_ctx"):
        sys.modules.pop(f"{name}_mod", None)


def test_errors_building_a_player_are_one_line_player_errors():
    with pytest.raises(roster.PlayerError, match="cocreation_agent: config must be an AgentConfig"):
        roster.build("cocreation_agent", {"config": "x"})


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


@pytest.mark.slow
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


@pytest.mark.slow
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

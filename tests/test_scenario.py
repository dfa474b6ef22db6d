"""Scenario files: strict validation with clear errors, and lookup."""

from __future__ import annotations

import re
import textwrap

import pytest

from cocreate_ma import scenario
from cocreate_ma.scenario.spec import ScenarioError

VALID = """
description = "random player and a passer"
duration_s = 5.0
seed = 3
[env]
ball_start = "seat_0"
control_hz = 20
[events]
ball_on_m_s = 0.1
[seats.seat_0]
player = "random"
params = { interval_s = 1.0 }
[seats.seat_1]
player = "responsive_passer"
params = { hold_s = 0.5 }
[meta]
note = "anything"
"""

HEAD = 'description = "d"\nduration_s = 5.0\n'
SEATS = '[seats.seat_0]\nplayer = "random"\n[seats.seat_1]\nplayer = "picker"\n'

# (file text, the key the error must name, words the reason must contain)
MALFORMED = [
    ("duration_s = 5.0\n" + SEATS, "description", "missing"),
    ('description = ""\nduration_s = 5.0\n' + SEATS, "description", "empty"),
    ("description = 3\nduration_s = 5.0\n" + SEATS, "description", "must be a string"),
    ('description = "d"\n' + SEATS, "duration_s", "missing"),
    ('description = "d"\nduration_s = "long"\n' + SEATS, "duration_s", "must be a number"),
    ('description = "d"\nduration_s = -1.0\n' + SEATS, "duration_s", "out of range"),
    (
        'description = "d"\nduration_s = 0.01\n' + SEATS,
        "duration_s",
        "shorter than one control step",
    ),
    ('description = "d"\nduration_s = true\n' + SEATS, "duration_s", "must be a number"),
    (HEAD + "seed = -4\n" + SEATS, "seed", "out of range"),
    (HEAD + "seed = 1.5\n" + SEATS, "seed", "must be an integer"),
    (HEAD + "duratoin_s = 3\n" + SEATS, "duratoin_s", "did you mean 'duration_s'"),
    (HEAD + "[enviroment]\n" + SEATS, "enviroment", "did you mean 'environment'|unknown key"),
    (HEAD + "env = 3\n" + SEATS, "env", "must be a table"),
    (HEAD + '[env]\nball_start = "left"\n' + SEATS, "env.ball_start", "not one of"),
    (
        HEAD + "[env]\nball_strat = 'seat_0'\n" + SEATS,
        "env.ball_strat",
        "did you mean 'ball_start'",
    ),
    (HEAD + "[env]\ncontrol_hz = 7\n" + SEATS, "env.control_hz", "whole multiple"),
    (HEAD + "[env]\ncontrol_hz = 20.5\n" + SEATS, "env.control_hz", "must be an integer"),
    (HEAD + '[env]\nphysics_hz = "fast"\n' + SEATS, "env.physics_hz", "must be an integer"),
    (HEAD + "[env]\nball_radius_m = -0.1\n" + SEATS, "env.ball_radius_m", "out of range"),
    (HEAD + "[env]\nreach_max_m = 0.5\n" + SEATS, "env.reach_max_m", "overlap"),
    (HEAD + "[env]\nposture_jitter = 0.9\n" + SEATS, "env.posture_jitter", "out of range"),
    (HEAD + '[env]\nworld = "afrod"\n' + SEATS, "env.world", "did you mean 'afford'"),
    (HEAD + "[env]\nworld = 3\n" + SEATS, "env.world", "must be a world's name"),
    (
        HEAD + '[env]\nworld = "afford"\nreach_max_m = 0.9\n' + SEATS,
        "env.reach_max_m",
        "overlap",
    ),
    (HEAD + "[env]\ngravity = 9.8\n" + SEATS, "env.gravity", "did you mean 'gravity_m_s2'"),
    (HEAD + "[events]\nball_on = 0.1\n" + SEATS, "events.ball_on", "did you mean"),
    (HEAD + "[events]\nball_on_m_s = -1.0\n" + SEATS, "events.ball_on_m_s", "negative"),
    (HEAD + "[events]\nhand_on_m_s = 'x'\n" + SEATS, "events.hand_on_m_s", "must be a number"),
    (HEAD, "seats.seat_0", "missing"),
    (HEAD + '[seats.seat_0]\nplayer = "random"\n', "seats.seat_1", "missing"),
    (HEAD + SEATS + '[seats.seat_2]\nplayer = "random"\n', "seats.seat_2", "unknown key"),
    (
        HEAD + "[seats.seat_0]\nparams = {}\n[seats.seat_1]\nplayer = 'picker'\n",
        "seats.seat_0.player",
        "missing",
    ),
    (
        HEAD + "[seats.seat_0]\nplayer = 5\n[seats.seat_1]\nplayer = 'picker'\n",
        "seats.seat_0.player",
        "non-empty string",
    ),
    (
        HEAD + "[seats.seat_0]\nplayer = 'ranodm'\n[seats.seat_1]\nplayer = 'picker'\n",
        "seats.seat_0.player",
        "did you mean 'random'",
    ),
    (
        HEAD + "[seats.seat_0]\nplayer = 'no_such_mod:X'\n[seats.seat_1]\nplayer = 'picker'\n",
        "seats.seat_0.player",
        "cannot import",
    ),
    (
        HEAD + "[seats.seat_0]\nplayer = 'random'\nparams = 3\n[seats.seat_1]\nplayer = 'picker'\n",
        "seats.seat_0.params",
        "must be a table",
    ),
    (
        HEAD + "[seats.seat_0]\nplayer = 'random'\nparams = { intervals = 1 }\n"
        "[seats.seat_1]\nplayer = 'picker'\n",
        "seats.seat_0.params",
        "did you mean 'interval_s'",
    ),
    (
        HEAD
        + "[seats.seat_0]\nplayer = 'random'\nplayr = 'x'\n[seats.seat_1]\nplayer = 'picker'\n",
        "seats.seat_0.playr",
        "did you mean 'player'",
    ),
    (HEAD + "seats = 'both'\n", "seats", "must be a table"),
    (HEAD + "meta = 1\n" + SEATS, "meta", "must be a table"),
    (HEAD + "[seats]\nseat_0 = 'random'\nseat_1 = 'picker'\n", "seats.seat_0", "must be a table"),
    ("description = 'd'\nduration_s = 5.0\n[env\n", "", "not valid TOML"),
    ("= nothing\n", "", "not valid TOML"),
    (HEAD + "duration_s = 6.0\n" + SEATS, "", "not valid TOML"),  # a key given twice
    (HEAD + "[env]\nphysics_hz = 1000000000\n" + SEATS, "env.physics_hz", "out of range"),
    (
        HEAD + "[env]\nphysics_hz = 9000\ncontrol_hz = 10\n" + SEATS,
        "env.physics_hz",
        "more than 500",
    ),
    (HEAD + "[env]\ngravity_m_s2 = nan\n" + SEATS, "env.gravity_m_s2", "must be finite"),
    (HEAD + "[env]\ngravity_m_s2 = 1e6\n" + SEATS, "env.gravity_m_s2", "out of range"),
    ('description = "d"\nduration_s = inf\n' + SEATS, "duration_s", "must be finite"),
    (HEAD + "seed = 18446744073709551616\n" + SEATS, "seed", "out of range"),
    (
        HEAD + "[seats.seat_0]\nplayer = 'cocreation_agent'\nparams = { gamma = nan }\n"
        "[seats.seat_1]\nplayer = 'picker'\n",
        "seats.seat_0.params.gamma",
        "must be finite, got nan",
    ),
    (
        HEAD + SEATS + "[meta]\n" + "a." * 3000 + "b = 1\n",
        r"meta\.a\.a\.a\.a\.a\.\.\.",
        "deeper",
    ),
    (HEAD + SEATS + "[meta]\nx = " + "[" * 5000 + "]" * 5000 + "\n", "", "nested too deeply"),
    (
        HEAD + "[seats.seat_0]\nplayer = 'os:system'\nparams = { command = 'id' }\n"
        "[seats.seat_1]\nplayer = 'picker'\n",
        "seats.seat_0.player",
        "neither a Player class",
    ),
    (
        HEAD + "[seats.seat_0]\nplayer = 'subprocess:Popen'\n[seats.seat_1]\nplayer = 'picker'\n",
        "seats.seat_0.player",
        "not a Player class",
    ),
]


@pytest.mark.parametrize(("text", "key", "reason"), MALFORMED)
def test_malformed_scenario_names_file_key_and_reason(tmp_path, text, key, reason):
    path = tmp_path / "bad.toml"
    path.write_text(text)
    with pytest.raises(ScenarioError) as info:
        scenario.load(path)
    err = info.value
    assert err.source == str(path)
    assert re.fullmatch(key, err.key) if "\\" in key else err.key == key, err.key
    assert pytest.importorskip("re").search(reason, err.reason), err.reason
    assert str(path) in str(err) and "\n" not in str(err)


def test_at_least_thirty_files_each_with_its_own_error(tmp_path):
    assert len(MALFORMED) >= 30
    messages = set()
    for i, (text, _, _) in enumerate(MALFORMED):
        path = tmp_path / f"bad{i}.toml"
        path.write_text(text)
        with pytest.raises(ScenarioError) as info:
            scenario.load(path)
        messages.add(str(info.value).replace(str(path), "FILE"))
    assert len(messages) == len(MALFORMED)


@pytest.mark.slow
def test_valid_scenario_is_frozen_data(tmp_path):
    path = tmp_path / "good.toml"
    path.write_text(VALID)
    spec = scenario.load(path)
    assert spec.id == "good" and spec.seed == 3 and spec.duration_s == 5.0
    assert spec.env["ball_start"] == "seat_0"
    assert spec.seats[1].params["hold_s"] == 0.5
    with pytest.raises(AttributeError):
        spec.seed = 4  # type: ignore[misc]
    with pytest.raises(TypeError):
        spec.env["control_hz"] = 10  # type: ignore[index]
    env = spec.make_env()
    assert env.max_cycles == 100
    players = spec.make_players()
    assert type(players[1]).__name__ == "ResponsivePasser" and players[1].hold_s == 0.5
    assert spec.as_dict()["seats"]["seat_0"]["player"] == "random"


def test_bad_parameter_values_surface_when_built(tmp_path):
    path = tmp_path / "v.toml"
    path.write_text(
        HEAD + "[seats.seat_0]\nplayer = 'random'\nparams = { interval_s = -1 }\n"
        "[seats.seat_1]\nplayer = 'picker'\n"
    )
    spec = scenario.load(path)
    with pytest.raises(ValueError, match="interval_s must be positive"):
        spec.make_players()


def test_lookup_by_path_name_and_search_path(tmp_path, monkeypatch):
    (tmp_path / "mine.toml").write_text(VALID)
    with pytest.raises(ScenarioError, match="unknown scenario"):
        scenario.load("mine")
    monkeypatch.setenv(scenario.ENV_PATH_VAR, str(tmp_path))
    assert scenario.load("mine").source == str(tmp_path / "mine.toml")
    assert "mine" in scenario.available()
    assert scenario.load(tmp_path / "mine.toml").id == "mine"
    with pytest.raises(ScenarioError, match="no such scenario file"):
        scenario.load(tmp_path / "absent.toml")


def test_unknown_name_suggests_the_nearest():
    with pytest.raises(ScenarioError, match="did you mean 'ball_passing'"):
        scenario.load("ball_pasing")


def test_scenario_names_in_the_search_path_shadow_bundled_ones(tmp_path, monkeypatch):
    (tmp_path / "rolling.toml").write_text(VALID)
    monkeypatch.setenv(scenario.ENV_PATH_VAR, str(tmp_path))
    assert scenario.load("rolling").description == "random player and a passer"


def test_bundled_scenarios_are_package_data():
    names = set(scenario.bundled())
    expected = {"ball_passing", "rolling", "drop_take", "feint", "complementary", "robot_robot"}
    assert expected | {f"paper_condition_{i}" for i in range(1, 5)} <= names
    assert textwrap.dedent("x") == "x"


def test_every_problem_is_listed_at_once(tmp_path):
    path = tmp_path / "many.toml"
    path.write_text(
        'description = ""\nduration_s = -1\nseed = 1.5\n[env]\ngravity_m_s2 = 1e6\n'
        "[events]\nball_on = 1\n[seats.seat_0]\nplayer = 'ranodm'\n"
    )
    with pytest.raises(ScenarioError) as info:
        scenario.load(path)
    keys = [e.key for e in info.value.errors]
    assert keys == [
        "description",
        "duration_s",
        "seed",
        "env.gravity_m_s2",
        "events.ball_on",
        "seats.seat_0.player",
        "seats.seat_1",
    ]
    assert "(and 6 more" in str(info.value) and "\n" not in str(info.value)
    assert all(str(path) in e.line and "\n" not in e.line for e in info.value.errors)


def test_building_a_seat_names_the_file_and_the_key(tmp_path):
    path = tmp_path / "cfg.toml"
    path.write_text(
        HEAD + "[seats.seat_0]\nplayer = 'cocreation_agent'\nparams = { config = 'x' }\n"
        "[seats.seat_1]\nplayer = 'picker'\n"
    )
    spec = scenario.load(path)
    with pytest.raises(ScenarioError) as info:
        spec.seats[0].check()
    assert info.value.source == str(path) and info.value.key == "seats.seat_0.params"
    assert "config must be an AgentConfig" in info.value.reason


def test_checking_a_seat_never_calls_a_factory(tmp_path):
    path = tmp_path / "factory.toml"
    path.write_text(
        HEAD + "[seats.seat_0]\nplayer = 'no_habituation_agent'\n"
        "[seats.seat_1]\nplayer = 'picker'\n"
    )
    spec = scenario.load(path)
    assert spec.seats[0].check() is False and spec.seats[1].check() is True


def test_every_unknown_key_of_a_table_is_reported(tmp_path):
    path = tmp_path / "typos.toml"
    path.write_text('durration_s = 10.0\nseedd = 3\n[seats.seat_0]\nplayer = "random"\n'
                    '[seats.seat_1]\nplayer = "random"\n')  # fmt: skip
    with pytest.raises(ScenarioError) as err:
        scenario.load(path)
    lines = [e.line for e in err.value.errors]
    assert any("durration_s: unknown key; did you mean 'duration_s'?" in x for x in lines)
    assert any("seedd: unknown key; did you mean 'seed'?" in x for x in lines), lines


@pytest.mark.slow
def test_a_named_world_and_its_overrides_reach_the_env(tmp_path):
    path = tmp_path / "w.toml"
    path.write_text(HEAD + '[env]\nworld = "afford"\nrestitution = 0.5\n' + SEATS)
    spec = scenario.load(path)
    env = spec.make_env(duration_s=1.0)
    try:
        config = env.world.config
        assert config.reach_max_m == 1.3 and config.restitution == 0.5
    finally:
        env.close()

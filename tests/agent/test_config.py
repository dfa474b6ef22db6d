"""AgentConfig.from_params: the one way scenario params and Python calls become a config."""

from __future__ import annotations

import dataclasses
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from cocreate_ma import scenario
from cocreate_ma.agent import (
    BALL_RULE,
    MEMORY_VARIANTS,
    PARTNER_RULE,
    AgentConfig,
    CoCreationAgent,
    MemoryConfig,
    RuleSpec,
)
from cocreate_ma.agent.config import PARAMS, PRESETS
from cocreate_ma.scenario.spec import ScenarioError

HAND_RULE = {
    "name": "hand",
    "target": "other",
    "context": ["own_reach", "other_reach"],
    "response": ["other_reach"],
    "response_low": [0.0],
    "response_high": [1.0],
}


def test_defaults_are_the_fast_preset_with_the_joint_memory() -> None:
    config = AgentConfig.from_params({})
    assert config == AgentConfig() == CoCreationAgent().config
    assert config.gamma == PRESETS["fast"]["gamma"] == 3.0
    assert config.memory == MEMORY_VARIANTS["joint"]
    assert (config.memory.action_bandwidth, config.memory.pool_info) == (0.1, False)
    assert config.memory.capacity == 5000
    pooled = AgentConfig.from_params({"memory": "pooled"}).memory
    assert config.memory == MemoryConfig() and config.memory.variant == "joint"
    assert pooled == MEMORY_VARIANTS["pooled"] and pooled.variant == "pooled"
    assert (pooled.action_bandwidth, pooled.pool_info) == (0.0, True)
    assert pooled.capacity > config.memory.capacity
    assert config.rules == (PARTNER_RULE, BALL_RULE)


def test_each_key_sets_only_itself() -> None:
    slow = AgentConfig.from_params({"preset": "slow", "beta": 0.3, "prior_weight": 2})
    assert (slow.gamma, slow.beta, slow.memory.prior_weight) == (1.0, 0.3, 2.0)
    assert isinstance(slow.memory.prior_weight, float)  # a TOML integer counts as a number
    # An explicit field wins over the preset.
    assert AgentConfig.from_params({"preset": "slow", "gamma": 2}).gamma == 2.0
    # The joint variant, and one memory field changed on top of it, nothing else.
    joint = AgentConfig.from_params({"memory": "joint", "capacity": 1000})
    assert joint.memory == dataclasses.replace(MEMORY_VARIANTS["joint"], capacity=1000)
    # No hidden side effect: a setting of the other variant is an error naming it.
    for key, value in (("pool_info", True), ("density_action_bandwidth", 0.2)):
        with pytest.raises(ValueError, match=f"{key} applies to the pooled memory only"):
            AgentConfig.from_params({key: value})
        with pytest.raises(ValueError, match=f"{key} applies to the pooled memory only"):
            AgentConfig.from_params({"memory": "joint", key: value})
        assert getattr(AgentConfig.from_params({"memory": "pooled", key: value}).memory, key)
    # ... and one the pooled variant would store as 0 is not dropped in silence.
    with pytest.raises(ValueError, match="action_bandwidth applies to the joint memory only"):
        AgentConfig.from_params({"memory": "pooled", "action_bandwidth": 0.1})
    # The variant is named by ``memory`` alone.
    with pytest.raises(ValueError, match="unknown parameter 'variant'"):
        AgentConfig.from_params({"variant": "pooled"})


def test_the_agent_and_the_baseline_compose_through_from_params() -> None:
    from partners.baselines import no_habituation_agent

    params: dict[str, Any] = {"preset": "slow", "memory": "joint", "rules": ["ball"]}
    assert CoCreationAgent(**params).config == AgentConfig.from_params(params)
    baseline = no_habituation_agent(**params).config
    assert baseline == dataclasses.replace(AgentConfig.from_params(params), habituation=False)
    with pytest.raises(ValueError, match="either a config or parameters"):
        CoCreationAgent(AgentConfig(), gamma=2.0)
    with pytest.raises(TypeError, match="config must be an AgentConfig"):
        CoCreationAgent("fast")  # type: ignore[arg-type]


@pytest.mark.parametrize(
    ("params", "message"),
    [
        ({"gama": 3}, "unknown parameter 'gama'; did you mean 'gamma'?"),
        (
            {"pool_infos": True},
            "unknown parameter 'pool_infos'; did you mean 'pool_info'?",
        ),
        ({"context_dim": 3}, "unknown parameter 'context_dim'"),  # each rule sets it
        (
            {"preset": "fats"},
            "preset must be one of fast, slow; got 'fats'; did you mean 'fast'?",
        ),
        ({"memory": "pooed"}, "memory must be one of pooled, joint; got 'pooed'"),
        ({"motion": "glide_grasp"}, "motion must be one of glide, min_jerk, jump"),
        ({"habit_fn": "tan"}, "did you mean 'tanh'?"),
        ({"gamma": "3"}, "gamma must be a number, got str '3'"),
        ({"habituation": 0}, "habituation must be true or false, got int 0"),
        ({"capacity": 2.5}, "capacity must be an integer, got float 2.5"),
        ({"context_bandwidth": "x"}, "context_bandwidth must be a number or a list"),
        ({"rules": "ball"}, "rules must be a list, got str 'ball'"),
        ({"rules": []}, "rules: at least one rule type"),
        ({"rules": ["ball", "ball"]}, "rules: names must be unique"),
        (
            {"rules": ["partnr"]},
            r"rules\[0\]: unknown rule type 'partnr'; did you mean 'partner'",
        ),
        ({"rules": [3]}, r"rules\[0\] must be a rule name or a table, got int 3"),
        (
            {"rules": ["ball", {**HAND_RULE, "respons": ["other_reach"]}]},
            r"rules\[1\]\.respons: unknown key; did you mean 'response'\?",
        ),
        ({"rules": [{"name": "x"}]}, r"rules\[0\]: missing target, context, response"),
        (
            {"rules": [{**HAND_RULE, "context": ["own_reach", "other_rech"]}]},
            "rule 'hand': context: unknown observation field 'other_rech';"
            " did you mean 'other_reach'?",
        ),
        (
            {"rules": [{**HAND_RULE, "target": "bal"}]},
            "target must be one of other, ball",
        ),
        (
            {"rules": [{**HAND_RULE, "response_low": ["0"]}]},
            r"response_low\[0\] must be a number",
        ),
        (
            {"rules": [{**HAND_RULE, "response_high": [1.0, 2.0]}]},
            "one number per response",
        ),
        (
            {"rules": [{**HAND_RULE, "response_high": [0.0]}]},
            "response_high must exceed",
        ),
    ],
)
def test_bad_params_are_one_line_value_errors_naming_the_key(
    params: dict[str, Any], message: str
) -> None:
    with pytest.raises(ValueError, match=message) as info:
        CoCreationAgent(**params)
    assert "\n" not in str(info.value)


def test_every_agent_and_memory_field_is_a_parameter() -> None:
    per_rule = {"context_dim", "response_dim", "response_low", "response_high"}
    fields = {f.name for f in dataclasses.fields(AgentConfig)} - {"memory"}
    # ``memory`` names the variant.
    memory = {f.name for f in dataclasses.fields(MemoryConfig)} - per_rule - {"variant"}
    assert {"preset", "memory"} | fields | memory == PARAMS


def _write(tmp_path: Path, params: str) -> Path:
    path = tmp_path / "custom_rules.toml"
    path.write_text(
        'description = "An agent with its own rule types."\n'
        "duration_s = 6.0\nseed = 4\n"
        '[env]\nball_start = "seat_0"\n'
        f'[seats.seat_0]\nplayer = "cocreation_agent"\nparams = {params}\n'
        '[seats.seat_1]\nplayer = "responsive_passer"\n'
    )
    return path


@pytest.mark.slow
def test_rule_types_declared_in_a_scenario_file_run_a_real_session(
    tmp_path: Path,
) -> None:
    pytest.importorskip("pybullet")
    from cocreate_ma.session import run_session

    path = _write(
        tmp_path,
        '{ preset = "slow", rules = ["ball", { name = "hand", target = "other",'
        ' context = ["own_reach", "own_height", "other_reach"], response = ["other_reach"],'
        " response_low = [0.0], response_high = [1.0] }] }",
    )
    spec = scenario.load(path)
    env = spec.make_env()
    try:
        players = spec.make_players()
        hand = RuleSpec("hand", "other", ("own_reach", "own_height", "other_reach"),
                        ("other_reach",), (0.0,), (1.0,))  # fmt: skip
        assert players[0].config.rules == (BALL_RULE, hand)  # type: ignore[attr-defined]
        traj = run_session(env, players, spec.seed)
    finally:
        env.close()
    columns = set(traj.table.column_names)
    assert {"seat0_info_hand", "seat0_ruled_ball", "seat0_surprise_hand"} <= columns
    assert not any(name.endswith("_partner") for name in columns if name.startswith("seat0"))
    decided = np.asarray(traj.table.column("seat0_decided"))
    assert np.nansum(decided) >= 5  # one decision a second (the first row precedes any)
    surprise = np.asarray(traj.table.column("seat0_surprise_hand"))
    assert np.any(surprise != 0)  # the hand rule observed and scored responses


def test_a_misspelt_field_in_a_scenario_file_names_the_file_the_seat_and_the_field(
    tmp_path: Path,
) -> None:
    path = _write(
        tmp_path,
        '{ rules = [{ name = "hand", target = "other", context = ["own_reach", "other_rech"],'
        ' response = ["other_reach"], response_low = [0.0], response_high = [1.0] }] }',
    )
    spec = scenario.load(path)
    with pytest.raises(ScenarioError) as info:
        spec.seats[0].check()
    assert info.value.source == str(path) and info.value.key == "seats.seat_0.params"
    assert "unknown observation field 'other_rech'; did you mean 'other_reach'?" in str(info.value)
    assert "\n" not in str(info.value)

"""Checkpoint: the agent's whole state saves to one file and a resumed agent continues exactly."""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from cocreate_ma.agent import CoCreationAgent
from cocreate_ma.agent.indices import HabitTrace
from cocreate_ma.players.contracts import Step
from cocreate_ma.world.observation import FIELDS


def _same_decision(d1: Any, d2: Any) -> None:
    assert np.array_equal(d1.action, d2.action)
    assert d1.info == d2.info


@pytest.mark.slow
def test_resumed_agent_continues_exactly_in_the_real_world(tmp_path: Path) -> None:
    pytest.importorskip("pybullet")
    import cocreate_ma
    from partners.passer import ResponsivePasser

    env = cocreate_ma.parallel_env(duration_s=60.0, ball_start="seat_0")
    agent, partner = CoCreationAgent(preset="fast"), ResponsivePasser()
    observations, _ = env.reset(seed=5)
    agent.reset(np.random.SeedSequence(6))
    partner.reset(np.random.SeedSequence(7))
    seats = env.possible_agents

    def step_env(first: Any) -> tuple[Any, Step, Step]:
        nonlocal observations
        second = partner.act(observations[seats[1]])
        obs, _, _, _, infos = env.step({seats[0]: first.action, seats[1]: second.action})
        observations = obs
        events, t_s = infos[seats[0]]["events"], infos[seats[0]]["t_s"]
        partner.observe(Step(t_s, 1, obs[seats[1]], events))
        return (
            obs,
            Step(t_s, 0, obs[seats[0]], events),
            Step(t_s, 1, obs[seats[1]], events),
        )

    for _ in range(400):  # 20 s at 20 Hz: 20 decisions, both memories filling
        decision = agent.act(observations[seats[0]])
        _, mine, _ = step_env(decision)
        agent.observe(mine)
    assert len(agent.action_history) >= 15 and all(len(r.memory) > 5 for r in agent._rules)

    path = tmp_path / "agent.ckpt"
    agent.save(path)
    resumed = CoCreationAgent.load(path)
    assert resumed.config == agent.config
    assert resumed.action_history == agent.action_history

    decided = 0
    for _ in range(600):  # 30 more seconds on identical inputs
        obs_now = observations[seats[0]]
        d1, d2 = agent.act(obs_now), resumed.act(obs_now)
        _same_decision(d1, d2)
        decided += int(d1.info["decided"])
        _, mine, _ = step_env(d1)
        agent.observe(mine)
        resumed.observe(mine)
    assert decided >= 25
    assert resumed.action_history == agent.action_history
    assert resumed.rng.bit_generator.state == agent.rng.bit_generator.state
    # Saving the resumed agent writes the same state.
    again = tmp_path / "again.ckpt"
    agent.save(path)
    resumed.save(again)
    with np.load(path) as x, np.load(again) as y:
        assert x.files == y.files
        for key in x.files:
            np.testing.assert_array_equal(x[key], y[key], err_msg=key)


def test_round_trip_keeps_non_default_config_and_rng(tmp_path: Path) -> None:
    agent = CoCreationAgent(preset="slow", habit_fn="tanh", beta=0.3, rules=["ball"], capacity=500)
    agent.reset(3)
    path = tmp_path / "a.npz"
    agent.save(path)
    resumed = CoCreationAgent.load(str(path))
    assert resumed.config == agent.config
    assert resumed.rng.random() == agent.rng.random()


def test_checkpoint_from_before_a_new_setting_still_loads(tmp_path: Path) -> None:
    # A checkpoint written before MemoryConfig had density_action_bandwidth
    # (format 1 all the same): the missing setting counts as its default.
    agent = CoCreationAgent(memory="joint")
    agent.reset(5)
    obs = np.full(len(FIELDS), 0.5, np.float32)
    for k in range(60):
        agent.act(obs)
        agent.observe(Step((k + 1) / 20, 0, obs, ()))
    path = tmp_path / "new.npz"
    agent.save(path)
    with np.load(path, allow_pickle=False) as data:
        arrays = {key: data[key] for key in data.files}
    meta = json.loads(str(arrays["meta"]))
    del meta["config"]["memory"]["density_action_bandwidth"]
    arrays["meta"] = np.asarray(json.dumps(meta))
    for key in [k for k in arrays if k.endswith("memory/config")]:
        text = str(arrays[key])
        assert "density_action_bandwidth=None, " in text
        arrays[key] = np.asarray(text.replace("density_action_bandwidth=None, ", ""))
    old = tmp_path / "old.npz"
    np.savez(old, **arrays)
    resumed = CoCreationAgent.load(old)
    assert resumed.config == agent.config
    _same_decision(resumed.act(obs), agent.act(obs))


@pytest.mark.parametrize("memory", ["pooled", "joint"])
def test_checkpoint_from_before_configs_named_their_variant_loads_as_it_behaved(
    tmp_path: Path, memory: str
) -> None:
    # Then the variant followed from action_bandwidth > 0 (0: the pooled one).
    agent = CoCreationAgent(memory=memory)
    agent.reset(6)
    obs = np.full(len(FIELDS), 0.4, np.float32)
    for k in range(60):
        agent.act(obs)
        agent.observe(Step((k + 1) / 20, 0, obs, ()))
    path = tmp_path / "new.npz"
    agent.save(path)
    with np.load(path, allow_pickle=False) as data:
        arrays = {key: data[key] for key in data.files}
    meta = json.loads(str(arrays["meta"]))
    del meta["config"]["memory"]["variant"]
    arrays["meta"] = np.asarray(json.dumps(meta))
    for key in [k for k in arrays if k.endswith("memory/config")]:
        text = str(arrays[key])
        assert f"variant='{memory}', " in text
        arrays[key] = np.asarray(text.replace(f"variant='{memory}', ", ""))
    old = tmp_path / "old.npz"
    np.savez(old, **arrays)
    resumed = CoCreationAgent.load(old)
    assert resumed.config == agent.config and resumed.config.memory.variant == memory
    _same_decision(resumed.act(obs), agent.act(obs))


@pytest.mark.parametrize(
    ("section", "key", "off", "on"),
    [
        ("", "trust_prior", 0.0, 1.0),
        ("memory", "estimator", "loo", "resubstitution"),
        ("memory", "truncation", 25.0, 5.0),
        ("memory", "truncation", math.inf, 5.0),
    ],
)
def test_checkpoint_with_a_removed_option_loads_only_if_it_was_off(
    tmp_path: Path, section: str, key: str, off: Any, on: Any
) -> None:
    agent = CoCreationAgent()
    agent.reset(2)
    path = tmp_path / "now.npz"
    agent.save(path)
    with np.load(path, allow_pickle=False) as data:
        arrays = {k: data[k] for k in data.files}
    meta = json.loads(str(arrays["meta"]))
    where = meta["config"][section] if section else meta["config"]
    for value in (off, on):
        where[key] = value
        old = tmp_path / "old.npz"
        np.savez(old, **{**arrays, "meta": np.asarray(json.dumps(meta))})
        if value == off:  # it behaved as this version does
            assert CoCreationAgent.load(old).config == agent.config
        else:
            with pytest.raises(ValueError, match=f"{key} = {value!r}, an option this version"):
                CoCreationAgent.load(old)


def test_full_habit_trace_reloads_into_the_same_slots() -> None:
    rng = np.random.default_rng(0)
    trace = HabitTrace(3, 0.2, capacity=16)
    for _ in range(37):
        trace.add(rng.random(3), int(rng.integers(0, 5)), float(rng.random()))
    copy = HabitTrace(3, 0.2, capacity=16)
    copy.load_state_dict(trace.state_dict())
    for _ in range(9):
        c = rng.random(3)
        np.testing.assert_array_equal(copy.habit(c), trace.habit(c))
        a, d = int(rng.integers(0, 5)), float(rng.random())
        assert copy.add(c, a, d) == trace.add(c, a, d)


def test_missing_corrupt_and_foreign_checkpoints_fail_clearly(tmp_path: Path) -> None:
    with pytest.raises(FileNotFoundError, match="no agent checkpoint"):
        CoCreationAgent.load(tmp_path / "nothing.npz")
    junk = tmp_path / "junk.npz"
    junk.write_bytes(b"not a checkpoint at all")
    with pytest.raises(ValueError, match="not a readable agent checkpoint"):
        CoCreationAgent.load(junk)
    good = tmp_path / "good.npz"
    CoCreationAgent().save(good)
    with np.load(good) as data:
        arrays = {k: data[k] for k in data.files}
    meta = json.loads(str(arrays["meta"]))

    def write(name: str, **changes: Any) -> Path:
        out = tmp_path / name
        with open(out, "wb") as f:
            np.savez(f, allow_pickle=False, **{**arrays, **changes})
        return out

    old = write("old.npz", meta=np.asarray(json.dumps({**meta, "format": "cocreate_ma/0"})))
    with pytest.raises(ValueError, match="checkpoint format 'cocreate_ma/0'"):
        CoCreationAgent.load(old)
    no_target = {k: v for k, v in arrays.items() if k != "agent/_target"}
    broken = tmp_path / "broken.npz"
    with open(broken, "wb") as f:
        np.savez(f, allow_pickle=False, **no_target)
    with pytest.raises(ValueError, match="corrupt agent checkpoint"):
        CoCreationAgent.load(broken)
    bad_mem = write("bad_mem.npz", **{"rule0/memory/config": np.asarray("MemoryConfig(other)")})
    with pytest.raises(ValueError, match="corrupt agent checkpoint"):
        CoCreationAgent.load(bad_mem)

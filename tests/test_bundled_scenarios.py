"""Every bundled scenario against the registries: parses, resolves, runs."""

from __future__ import annotations

import pytest

from cocreate_ma import scenario
from cocreate_ma.players import registry as roster
from cocreate_ma.session import run_session

BUNDLED = sorted(scenario.bundled())


@pytest.mark.slow
@pytest.mark.parametrize("name", BUNDLED)
def test_bundled_scenario_is_complete_and_runs(name):
    spec = scenario.load(name)
    assert spec.id == name and spec.description
    for seat in spec.seats:
        factory = roster.resolve(seat.player)  # every player exists
        accepted = roster.accepted_params(factory)
        unused = set(seat.params) - accepted if accepted is not None else set()
        assert not unused, f"{name}: parameters {unused} are not used by {seat.player}"
    env = spec.make_env(duration_s=10.0)
    trajectory = run_session(env, spec.make_players(), spec.seed)
    env.close()
    assert len(trajectory) == 10 * env.world.config.control_hz + 1


def test_the_paper_conditions_are_there():
    durations = {i: scenario.load(f"paper_condition_{i}").duration_s for i in range(1, 5)}
    assert durations == {1: 60.0, 2: 180.0, 3: 180.0, 4: 840.0}
    presets = {i: scenario.load(f"paper_condition_{i}").seats[0].params["preset"] for i in (1, 3)}
    assert presets == {1: "fast", 3: "slow"}
    partners = {scenario.load(f"paper_condition_{i}").seats[1].player for i in range(1, 5)}
    assert partners == {"naive_participant"}  # the paper's participants
    robots = [seat.player for seat in scenario.load("robot_robot").seats]
    assert robots == ["cocreation_agent", "cocreation_agent"]


def test_a_regular_install_ships_the_bundled_scenarios(tmp_path):
    """Not only the editable install: the TOML files are package data of the wheel."""
    import subprocess
    import sys
    import zipfile
    from pathlib import Path

    root = Path(__file__).resolve().parents[1]
    subprocess.run(
        [sys.executable, "-m", "pip", "wheel", "-q", "--no-deps", "-w", str(tmp_path), str(root)],
        check=True,
        capture_output=True,
        timeout=600,
    )
    (wheel,) = tmp_path.glob("cocreate_ma-*.whl")
    names = set(zipfile.ZipFile(wheel).namelist())
    assert {f"scenarios/{name}.toml" for name in BUNDLED} <= names
    assert {"partners/passer.py", "cocreate_ma/py.typed"} <= names

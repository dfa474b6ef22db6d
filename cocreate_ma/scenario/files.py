"""Finding and reading scenario files: by path, by name on the search path, bundled."""

from __future__ import annotations

import os
import tomllib
from collections.abc import Mapping
from importlib import resources
from pathlib import Path
from typing import Any

from cocreate_ma.scenario.checks import validate
from cocreate_ma.scenario.spec import ENV_PATH_VAR, MAX_DEPTH, Scenario, ScenarioError
from cocreate_ma.suggest import did_you_mean

__all__ = ["available", "bundled", "find", "load", "parse", "search_path"]


def bundled() -> dict[str, Path]:
    """Bundled scenario names -> files."""
    root = resources.files("scenarios")
    return {
        Path(entry.name).stem: Path(str(entry))
        for entry in root.iterdir()
        if entry.name.endswith(".toml")
    }


def search_path() -> list[Path]:
    """Directories named by ``COCREATE_SCENARIO_PATH``."""
    value = os.environ.get(ENV_PATH_VAR, "")
    return [Path(p) for p in value.split(os.pathsep) if p]


def available() -> dict[str, Path]:
    """Every scenario name -> file; the search path shadows bundled names."""
    found = bundled()
    for directory in reversed(search_path()):
        if directory.is_dir():
            found.update({p.stem: p for p in sorted(directory.glob("*.toml"))})
    return dict(sorted(found.items()))


def find(name_or_path: str | os.PathLike[str]) -> Path:
    """The file of a scenario given by path or name.

    Raises:
        ScenarioError: Not found (with the nearest names).
    """
    text = str(name_or_path)
    path = Path(text)
    if path.suffix == ".toml" or os.sep in text:
        if not path.is_file():
            raise ScenarioError(text, "", "no such scenario file")
        return path
    for directory in search_path():
        candidate = directory / f"{text}.toml"
        if candidate.is_file():
            return candidate
    known = bundled()
    if text in known:
        return known[text]
    hint = did_you_mean(text, available(), n=3)
    raise ScenarioError(text, "", f"unknown scenario{hint} (see `cocreate scenarios`)")


def load(name_or_path: str | os.PathLike[str]) -> Scenario:
    """Find, read and validate a scenario.

    Raises:
        ScenarioError: Not found, not TOML, or invalid (file, key and reason).
    """
    path = find(name_or_path)
    try:
        data = tomllib.loads(path.read_text(encoding="utf-8"))
    except tomllib.TOMLDecodeError as exc:
        raise ScenarioError(str(path), "", f"not valid TOML: {exc}") from None
    except UnicodeDecodeError as exc:
        raise ScenarioError(str(path), "", f"not UTF-8 text: {exc}") from None
    except RecursionError:
        raise ScenarioError(
            str(path), "", f"not readable: nested too deeply (at most {MAX_DEPTH} levels)"
        ) from None
    return parse(data, source=str(path), scenario_id=path.stem)


def parse(data: Mapping[str, Any], source: str, scenario_id: str) -> Scenario:
    """Validate parsed TOML data as a scenario (:func:`cocreate_ma.scenario.checks.validate`).

    Raises:
        ScenarioError: Every problem found (``errors``), each naming the key.
    """
    return validate(data, source, scenario_id)

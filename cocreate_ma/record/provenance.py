"""Provenance: what a trajectory's sidecar records about how it was made."""

from __future__ import annotations

import dataclasses
import functools
import hashlib
import subprocess
import sys
from pathlib import Path
from typing import Any

from cocreate_ma import fpenv
from cocreate_ma.players.contracts import HasConfig

#: The source checkout this package runs from (for an editable install).
_ROOT = Path(__file__).resolve().parents[2]
LOCK_FILE = _ROOT / "requirements.lock"


def versions() -> dict[str, str]:
    """Versions of Python and the packages a session depends on, and how it was built.

    Besides the package versions: ``commit``, the project's git commit
    (``-dirty`` with uncommitted changes; ``unknown`` outside a checkout);
    ``lock_sha256``, the SHA-256 of ``requirements.lock`` (``not found``
    outside a checkout); ``libm``, the C maths the process runs with
    (:func:`cocreate_ma.fpenv.describe`).
    """
    return dict(_versions())


@functools.cache
def _versions() -> dict[str, str]:
    from importlib import metadata

    out = {"python": sys.version.split()[0]}
    for name in (
        "cocreate_ma",
        "numpy",
        "scipy",
        "numba",
        "pybullet",
        "pettingzoo",
        "gymnasium",
        "pyarrow",
    ):
        try:
            out[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            out[name] = "not installed"
    out["commit"] = _commit()
    out["lock_sha256"] = (
        hashlib.sha256(LOCK_FILE.read_bytes()).hexdigest() if LOCK_FILE.is_file() else "not found"
    )
    out["libm"] = fpenv.describe()
    return out


def _commit() -> str:
    def git(*args: str) -> subprocess.CompletedProcess[str]:
        return subprocess.run(
            ["git", "-C", str(_ROOT), *args], capture_output=True, text=True, timeout=10
        )

    try:
        head = git("rev-parse", "HEAD")
        if head.returncode:
            return "unknown"
        dirty = git("status", "--porcelain", "--untracked-files=no").stdout.strip()
    except (OSError, subprocess.SubprocessError):
        return "unknown"
    return head.stdout.strip() + ("-dirty" if dirty else "")


def env_parameters(env: Any) -> dict[str, Any]:
    """Every parameter of an env: its arguments and the whole world config."""
    return {
        "max_cycles": env.max_cycles,
        "ball_start": env.ball_start,
        "posture_jitter": env.posture_jitter,
        "world": dataclasses.asdict(env.world.config),
        "events": dataclasses.asdict(env.event_config),
    }


def player_parameters(player: Any) -> dict[str, Any]:
    """A player's class, its public, plain-valued attributes and its dataclass ``config``."""
    cls = type(player)
    params: dict[str, Any] = {
        k: v
        for k, v in vars(player).items()
        if not k.startswith("_") and isinstance(v, int | float | str | bool | tuple | list)
    }
    config = player.config if isinstance(player, HasConfig) else None
    if config is not None and hasattr(config, "__dataclass_fields__"):
        params["config"] = dataclasses.asdict(config)
    return {"class": f"{cls.__module__}:{cls.__qualname__}", "params": params}

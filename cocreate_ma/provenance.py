"""Provenance: what a trajectory's sidecar records about how it was made."""

from __future__ import annotations

import dataclasses
import sys
from typing import Any


def versions() -> dict[str, str]:
    """Versions of Python and the packages a session depends on."""
    from importlib import metadata

    out = {"python": sys.version.split()[0]}
    for name in ("cocreate_ma", "numpy", "scipy", "pybullet", "pettingzoo", "gymnasium", "pyarrow"):
        try:
            out[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            out[name] = "not installed"
    return out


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
    """A player's class and its public, plain-valued attributes."""
    cls = type(player)
    params: dict[str, Any] = {
        k: v
        for k, v in vars(player).items()
        if not k.startswith("_") and isinstance(v, int | float | str | bool | tuple | list)
    }
    config = getattr(player, "config", None)
    if config is not None and hasattr(config, "__dataclass_fields__"):
        params["config"] = dataclasses.asdict(config)
    return {"class": f"{cls.__module__}:{cls.__qualname__}", "params": params}

"""How a person's keys, stick and buttons become a hand's motion (no pygame).

The paper's participants used a DualShock 3: the analog stick moved the hand
in the sagittal plane and a button closed it. A :class:`InputMapping` says
which keys, axes and buttons do that; the defaults are below and in
``docs/play.md``, and a TOML file overrides any of them
(``cocreate play --mapping FILE``)::

    [pad]                      # any SDL game pad, through pygame's joystick API
    horizontal_axis = 0        # left stick, x: the hand moves left / right on screen
    vertical_axis = 1          # left stick, y (SDL: pushed up is negative)
    invert_vertical = true     # so pushing the stick up raises the hand
    grasp_buttons = [0, 5]     # DualShock 3 on Linux: cross, R1 (Xbox: A, RB)
    deadzone = 0.15            # stick deflection below this counts as centred
    mode = "rate"              # "rate": deflection is speed; "position": it is the place

    [keys]                     # pygame key names (pygame.key.name)
    left = ["left", "a"]
    right = ["right", "d"]
    up = ["up", "w"]
    down = ["down", "s"]
    grasp = ["space"]

    [motion]
    speed_per_s = 1.0          # posture units per second at full deflection / a held key
    grasp_rate_per_s = 3.0     # how fast grasp ramps toward 0.8 (held) or 0.2 (released)

Directions are on the screen, not in the seat's own frame: "right" moves the
hand to the right whichever seat it is, so for seat 1 (on the right) "left"
reaches toward the other. The mouse needs no mapping: the hand goes where
the pointer is (within its range) and the left button closes it.

An input is a plain event dict (the lines of ``input_log.jsonl``, see
:mod:`cocreate_ma.live.person`); :class:`InputState` folds such events into what
is held now.
"""

from __future__ import annotations

import dataclasses
import tomllib
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from cocreate_ma.suggest import did_you_mean

__all__ = ["InputMapping", "InputState", "MappingError", "load_mapping"]

INPUTS = ("gamepad", "keyboard", "mouse")
MODES = ("rate", "position")


class MappingError(ValueError):
    """A mapping file or value that cannot be used (the message says which key)."""


@dataclass(frozen=True)
class InputMapping:
    """Which controls move the hand, and how fast.

    Attributes:
        horizontal_axis: Pad axis that moves the hand left / right on screen.
        vertical_axis: Pad axis that moves it up / down.
        invert_horizontal: Negate the horizontal axis.
        invert_vertical: Negate the vertical axis (SDL reports a stick pushed
            up as negative, so the default is True).
        grasp_buttons: Pad buttons that close the hand while held.
        deadzone: Axis values below this in magnitude are 0; the rest is
            rescaled to reach 1 at full deflection.
        mode: ``"rate"``: the stick's deflection is the hand's speed (let go,
            the hand stays); ``"position"``: the deflection is the hand's
            place in its range (let go, it returns to the middle).
        left, right, up, down, grasp: pygame key names for each control.
        speed_per_s: Posture units per second at full deflection or a held key.
        grasp_rate_per_s: Rate at which the grasp ramps toward 0.8 while a
            grasp control is held and toward 0.2 otherwise.
    """

    horizontal_axis: int = 0
    vertical_axis: int = 1
    invert_horizontal: bool = False
    invert_vertical: bool = True
    grasp_buttons: tuple[int, ...] = (0, 5)
    deadzone: float = 0.15
    mode: str = "rate"
    left: tuple[str, ...] = ("left", "a")
    right: tuple[str, ...] = ("right", "d")
    up: tuple[str, ...] = ("up", "w")
    down: tuple[str, ...] = ("down", "s")
    grasp: tuple[str, ...] = ("space",)
    speed_per_s: float = 1.0
    grasp_rate_per_s: float = 3.0

    def __post_init__(self) -> None:
        """Validate; raise MappingError naming the field."""
        if self.mode not in MODES:
            raise MappingError(f"mode must be one of {MODES}, got {self.mode!r}")
        if not 0.0 <= self.deadzone < 1.0:
            raise MappingError(f"deadzone must be in [0, 1), got {self.deadzone}")
        for name in ("speed_per_s", "grasp_rate_per_s"):
            if not getattr(self, name) > 0:
                raise MappingError(f"{name} must be positive, got {getattr(self, name)}")
        for name in ("horizontal_axis", "vertical_axis"):
            if getattr(self, name) < 0:
                raise MappingError(f"{name} must be >= 0, got {getattr(self, name)}")
        if self.horizontal_axis == self.vertical_axis:
            raise MappingError("horizontal_axis and vertical_axis must differ")

    def as_dict(self) -> dict[str, Any]:
        """Plain data (for the input log's header and the sidecar)."""
        return {k: list(v) if isinstance(v, tuple) else v for k, v in self.as_items()}

    def as_items(self) -> list[tuple[str, Any]]:
        """``(field, value)`` pairs in declaration order."""
        return [(f.name, getattr(self, f.name)) for f in dataclasses.fields(self)]

    @classmethod
    def from_dict(cls, values: Mapping[str, Any]) -> InputMapping:
        """A mapping from plain data (the inverse of :meth:`as_dict`)."""
        known = {f.name: f for f in dataclasses.fields(cls)}
        kwargs: dict[str, Any] = {}
        for key, value in values.items():
            if key not in known:
                raise MappingError(f"unknown mapping key {key!r}{did_you_mean(key, known)}")
            kwargs[key] = tuple(value) if isinstance(value, list) else value
        return cls(**kwargs)


#: TOML tables of a mapping file and the fields each may set.
_SECTIONS: dict[str, tuple[str, ...]] = {
    "pad": (
        "horizontal_axis",
        "vertical_axis",
        "invert_horizontal",
        "invert_vertical",
        "grasp_buttons",
        "deadzone",
        "mode",
    ),
    "keys": ("left", "right", "up", "down", "grasp"),
    "motion": ("speed_per_s", "grasp_rate_per_s"),
}


def load_mapping(path: str | Path) -> InputMapping:
    """Read a mapping file (TOML, tables ``[pad]``, ``[keys]``, ``[motion]``).

    Raises:
        MappingError: Not TOML, an unknown table or key (with the nearest
            valid one), or a bad value; the message names the file.
    """
    path = Path(path)
    try:
        data = tomllib.loads(path.read_text())
    except (OSError, tomllib.TOMLDecodeError) as exc:
        raise MappingError(f"{path}: {exc}") from exc
    values: dict[str, Any] = {}
    for section, table in data.items():
        if section not in _SECTIONS or not isinstance(table, dict):
            hint = did_you_mean(section, _SECTIONS, show=lambda s: f"[{s}]")
            raise MappingError(f"{path}: unknown table [{section}]{hint}")
        for key, value in table.items():
            if key not in _SECTIONS[section]:
                hint = did_you_mean(key, _SECTIONS[section])
                raise MappingError(f"{path}: [{section}] unknown key {key!r}{hint}")
            if section == "keys" and isinstance(value, str):
                value = [value]
            values[key] = value
    try:
        return InputMapping.from_dict(values)
    except (MappingError, TypeError) as exc:
        raise MappingError(f"{path}: {exc}") from exc


@dataclass
class InputState:
    """What the person holds now, folded from input events.

    Attributes:
        mapping: The mapping that gives keys, axes and buttons their meaning.
        keys: Key names held down.
        axes: Last value of each pad axis.
        buttons: Pad buttons held down.
        mouse_button: The mouse's left button is held.
        pointer_m: Where the mouse points, world (x, z) in metres, or None.
    """

    mapping: InputMapping
    keys: set[str] = field(default_factory=set)
    axes: dict[int, float] = field(default_factory=dict)
    buttons: set[int] = field(default_factory=set)
    mouse_button: bool = False
    pointer_m: tuple[float, float] | None = None

    def apply(self, event: Mapping[str, Any]) -> None:
        """Fold in one input event (unknown types are ignored)."""
        kind = event.get("type")
        if kind == "key":
            (self.keys.add if event["down"] else self.keys.discard)(str(event["key"]))
        elif kind == "axis":
            self.axes[int(event["axis"])] = float(event["value"])
        elif kind == "button":
            (self.buttons.add if event["down"] else self.buttons.discard)(int(event["button"]))
        elif kind == "mouse_move":
            self.pointer_m = (float(event["x_m"]), float(event["z_m"]))
        elif kind == "mouse_button" and int(event["button"]) == 1:
            self.mouse_button = bool(event["down"])
        elif kind == "pad_removed":
            # A pad that is gone holds nothing: no stuck button or deflection.
            self.axes.clear()
            self.buttons.clear()

    def grasp_held(self) -> bool:
        """Whether any grasp control is held (a key, a pad button, the mouse)."""
        m = self.mapping
        return (
            bool(self.keys.intersection(m.grasp))
            or bool(self.buttons.intersection(m.grasp_buttons))
            or self.mouse_button
        )

    def _axis(self, index: int, invert: bool) -> float:
        value = self.axes.get(index, 0.0)
        dz = self.mapping.deadzone
        if abs(value) < dz:
            return 0.0
        scaled = (abs(value) - dz) / (1.0 - dz) * (1.0 if value > 0 else -1.0)
        scaled = min(max(scaled, -1.0), 1.0)
        return -scaled if invert else scaled

    def stick(self) -> tuple[float, float]:
        """The pad's (right, up) deflection in [-1, 1], deadzone applied."""
        m = self.mapping
        return (
            self._axis(m.horizontal_axis, m.invert_horizontal),
            self._axis(m.vertical_axis, m.invert_vertical),
        )

    def key_direction(self) -> tuple[float, float]:
        """The held arrow keys' (right, up) direction, each -1, 0 or 1."""
        m = self.mapping

        def held(names: tuple[str, ...]) -> float:
            return 1.0 if self.keys.intersection(names) else 0.0

        return held(m.right) - held(m.left), held(m.up) - held(m.down)

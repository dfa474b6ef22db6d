"""The layout of a seat's observation vector: names, indices and bounds.

A pure module (no pybullet) so players can read observations by name without
importing the physics. Every quantity is ego-centric: "reach" coordinates run
from the observing seat's own body (0) toward the other seat, in units of one
hand's reach range, so a ball at the observer's fully extended hand has
``ball_reach`` 1. "height" runs from the floor (0: a ball resting on the floor,
or a hand holding it there) to the top of the hands' range (1). Velocities are
in those units per second. Seat 1's vector is the mirror image of seat 0's, so
one policy plays either seat unchanged.

The other seat's posture is given in *its own* ego frame (its reach from its
own body), which is what makes the layout symmetric; ``other_hand_reach`` is
where the other's hand is in the observer's reach frame (heights share one
frame), so "reach toward the other's hand" needs no geometry.

Where things are in those units (the middle, the walls, the floor a ball can
lie on, the balls a hand can take) follows from the world's
:class:`~cocreate_ma.world.config.WorldConfig`; :class:`Geometry` holds these
landmarks and :class:`View` answers the usual questions with them
(``view.ball_on_my_side``, ``view.ball_within_reach``). The landmarks are the
same for both seats, since each sees the world in its own mirrored frame.

Both seats' vectors of a world state are :func:`observations` (the env's
observations). The env's global state (``env.state()``, for centralised
critics) is laid out here too: :data:`STATE_FIELDS`, in one world frame for
both seats.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from functools import lru_cache
from typing import Final

import numpy as np

from cocreate_ma.world.config import WorldConfig
from cocreate_ma.world.state import WorldState

#: Field names, in order.
FIELDS: Final[tuple[str, ...]] = (
    "own_reach",
    "own_height",
    "own_grasp",
    "own_reach_vel",
    "own_height_vel",
    "other_reach",
    "other_height",
    "other_grasp",
    "other_reach_vel",
    "other_height_vel",
    "ball_reach",
    "ball_height",
    "ball_reach_vel",
    "ball_height_vel",
    "i_hold",
    "other_holds",
    "other_hand_reach",
)

#: Index of each field in the observation vector.
INDEX: Final[dict[str, int]] = {name: i for i, name in enumerate(FIELDS)}

#: Index slices of the postures, for convenience.
OWN_POSTURE: Final[slice] = slice(0, 3)
OTHER_POSTURE: Final[slice] = slice(5, 8)

#: Reach beyond which an arm counts as extended, and below which as pulled
#: back (ego units): the detectors, the funnel and the partners share them.
EXTENDED_REACH: Final[float] = 0.6
RETRACTED_REACH: Final[float] = 0.45
#: Hand speed bound in posture units per second (the env's speed limit is lower).
HAND_VEL_BOUND: Final[float] = 4.0
#: Ball speed bound in reach units per second; faster balls are clipped.
BALL_VEL_BOUND: Final[float] = 20.0
#: Ball position bounds (reach, height). The ball can lie between the two
#: bodies, so its reach runs a little below 0 and well beyond 1.
BALL_REACH_BOUNDS: Final[tuple[float, float]] = (-0.5, 2.5)
BALL_HEIGHT_BOUNDS: Final[tuple[float, float]] = (-0.2, 6.0)


def bounds() -> tuple[np.ndarray, np.ndarray]:
    """Return the (low, high) float32 bounds of the observation vector."""
    low = np.zeros(len(FIELDS), dtype=np.float32)
    high = np.ones(len(FIELDS), dtype=np.float32)
    for name in ("own_reach_vel", "own_height_vel", "other_reach_vel", "other_height_vel"):
        low[INDEX[name]], high[INDEX[name]] = -HAND_VEL_BOUND, HAND_VEL_BOUND
    for name in ("ball_reach_vel", "ball_height_vel"):
        low[INDEX[name]], high[INDEX[name]] = -BALL_VEL_BOUND, BALL_VEL_BOUND
    low[INDEX["ball_reach"]], high[INDEX["ball_reach"]] = BALL_REACH_BOUNDS
    low[INDEX["other_hand_reach"]], high[INDEX["other_hand_reach"]] = BALL_REACH_BOUNDS
    low[INDEX["ball_height"]], high[INDEX["ball_height"]] = BALL_HEIGHT_BOUNDS
    return low, high


#: The bounds, made once: every observation is clipped to them.
_LOW, _HIGH = bounds()
#: Both rows' bounds, one after the other, as float64: the clip works in place on one array.
_LOW_2, _HIGH_2 = np.tile(_LOW.astype(float), 2), np.tile(_HIGH.astype(float), 2)


def observations(state: WorldState, config: WorldConfig) -> np.ndarray:
    """Both seats' observation vectors of a world state, clipped to :func:`bounds`.

    Row ``s`` is seat ``s``'s vector (:data:`FIELDS`, in its own ego frame),
    float32, shape (2, 17). :class:`Observer` does the same for one world,
    called every control step.
    """
    return Observer(config)(state)


class Observer:
    """:func:`observations` in one world: its constants read once.

    Args:
        config: The world.
    """

    __slots__ = ("_constants",)

    def __init__(self, config: WorldConfig) -> None:
        cfg = config
        d, r0, rr, hr = cfg.seat_distance_m, cfg.reach_min_m, cfg.reach_range_m, cfg.height_range_m
        # rest_z(x) = floor_z(x) + lift, with the same operations as WorldConfig.
        lift = cfg.ball_radius_m * math.sqrt(1.0 + cfg.floor_gradient**2)
        self._constants = (d, r0, rr, hr, cfg.floor_gradient, lift)

    def __call__(self, state: WorldState) -> np.ndarray:
        """Both seats' vectors of ``state`` (as :func:`observations`)."""
        d, r0, rr, hr, g, lift = self._constants
        (bx, bz), (bvx, bvz) = state.ball_pos_m.tolist(), state.ball_vel_m_s.tolist()
        (hx0, _), (hx1, _) = state.hand_pos_m.tolist()
        (p0, p1), (v0, v1) = state.posture.tolist(), state.posture_vel.tolist()
        height = (bz - (abs(bx) * g + lift)) / hr
        holds0, holds1 = float(state.holder == 0), float(state.holder == 1)
        # Each row: own posture and rates, the other's, then the ball and holder.
        seat0, seat1 = p0 + v0, p1 + v1
        flat = np.array(
            [
                *seat0,
                *seat1,
                *((bx + d - r0) / rr, height, bvx / rr, bvz / hr),
                *(holds0, holds1, (hx1 + d - r0) / rr),
                *seat1,
                *seat0,
                *((-bx + d - r0) / rr, height, -bvx / rr, bvz / hr),
                *(holds1, holds0, (-hx0 + d - r0) / rr),
            ]
        )
        np.maximum(flat, _LOW_2, out=flat)
        np.minimum(flat, _HIGH_2, out=flat)
        vecs: np.ndarray = flat.astype(np.float32).reshape(2, len(FIELDS))
        return vecs


@dataclass(frozen=True)
class Geometry:
    """The world's landmarks in ego units (reach along the floor, as in :data:`FIELDS`).

    Attributes:
        middle_reach: Reach of the middle of the floor (x = 0), the border
            between my side and the other's; ``(d - r0) / (r1 - r0)`` for
            seat distance ``d`` and the hand's reach from ``r0`` to ``r1``
            (0.895 with the default world).
        own_wall_reach: Reach of my own body (the wall behind my hand); negative.
        other_wall_reach: Reach of the other's body, beyond the middle.
        floor_reach: (low, high) reach of the centre of a ball lying on the
            floor: a ball radius in from each wall. ``ball_reach`` of a free
            ball at rest is inside it.
        grip_reach: How far a held ball's centre is beyond the hand that holds
            it (hand radius plus ball radius): a hand at reach ``r`` holds the
            ball at ``ball_reach`` ``r + grip_reach``.
        held_ball_reach: (low, high) ``ball_reach`` of a ball in my hand, from
            hand reach 0 to 1.
        grasp_reach: (low, high) ``ball_reach`` of the balls my closed hand
            can take when level with them (hand centre within hand radius,
            ball radius and touch margin of the ball's centre), hand reach
            0 to 1.
        grasp_height: Highest ``ball_height`` my hand can take a ball at
            (hand height 1 plus the same contact distance, in height units).
    """

    middle_reach: float
    own_wall_reach: float
    other_wall_reach: float
    floor_reach: tuple[float, float]
    grip_reach: float
    held_ball_reach: tuple[float, float]
    grasp_reach: tuple[float, float]
    grasp_height: float

    @classmethod
    def of(cls, config: WorldConfig) -> Geometry:
        """The landmarks of a world, in ego units (the same for either seat)."""
        return _geometry(config)


@lru_cache(maxsize=32)
def _geometry(cfg: WorldConfig) -> Geometry:
    rr = cfg.reach_range_m

    def reach(x_m: float) -> float:  # seat 0's ego reach of a world x
        return float(cfg.ego_reach_height(0, np.array([x_m, 0.0]))[0])

    d, ball = cfg.seat_distance_m, cfg.ball_radius_m
    grip = (cfg.hand_radius_m + ball) / rr
    touch = (cfg.hand_radius_m + ball + cfg.touch_margin_m) / rr
    return Geometry(
        middle_reach=reach(0.0),
        own_wall_reach=reach(-d),
        other_wall_reach=reach(d),
        floor_reach=(reach(-d + ball), reach(d - ball)),
        grip_reach=grip,
        held_ball_reach=(grip, 1.0 + grip),
        grasp_reach=(-touch, 1.0 + touch),
        grasp_height=1.0 + (touch * rr) / cfg.height_range_m,
    )


#: The landmarks of the default world (:class:`~cocreate_ma.world.config.WorldConfig()`).
DEFAULT_GEOMETRY: Final[Geometry] = Geometry.of(WorldConfig())


class View:
    """Named, read-only access to one observation vector (``view.ball_reach``).

    Args:
        vector: A seat's observation (see :data:`FIELDS`).
        geometry: The landmarks of the world it comes from
            (``Geometry.of(config)``); the default world's if omitted.
    """

    __slots__ = ("geometry", "vector")

    def __init__(self, vector: np.ndarray, geometry: Geometry = DEFAULT_GEOMETRY) -> None:
        self.vector = vector
        self.geometry = geometry

    def __getattr__(self, name: str) -> float:
        try:
            return float(self.vector[INDEX[name]])
        except KeyError:
            raise AttributeError(f"no observation field {name!r}; fields: {FIELDS}") from None

    @property
    def middle_reach(self) -> float:
        """Reach of the middle of the floor (see :class:`Geometry`)."""
        return self.geometry.middle_reach

    @property
    def ball_on_my_side(self) -> bool:
        """The ball is between my body and the middle (wherever it is, held or not)."""
        return float(self.vector[INDEX["ball_reach"]]) < self.geometry.middle_reach

    @property
    def ball_within_reach(self) -> bool:
        """My hand can get to the ball and take it (inside ``grasp_reach`` and ``grasp_height``)."""
        low, high = self.geometry.grasp_reach
        height = float(self.vector[INDEX["ball_height"]])
        reach = float(self.vector[INDEX["ball_reach"]])
        return low <= reach <= high and height <= self.geometry.grasp_height

    @property
    def hand_reach_to_ball(self) -> float:
        """The hand reach (clipped to [0, 1]) that puts the ball in front of my hand."""
        reach = float(self.vector[INDEX["ball_reach"]]) - self.geometry.grip_reach
        return min(max(reach, 0.0), 1.0)


def _field(index: int) -> property:
    def read(view: View) -> float:
        return float(view.vector[index])

    return property(read, doc=f"The observation's ``{FIELDS[index]}`` (:data:`FIELDS`).")


# Each field a property: ``__getattr__`` (kept for the error on a wrong name)
# comes only after a failed lookup, which cost a partner some 6 us a step.
for _index, _name in enumerate(FIELDS):
    setattr(View, _name, _field(_index))


# ----------------------------------------------------------------- global state
#: Fields of the global state vector (``env.state()``), in order: one world
#: frame for both seats (x in metres, seat 0 on the left at negative x), for
#: centralised critics. ``time_fraction`` is the share of the episode gone
#: (0 after reset, 1 at truncation); ``seat{s}_target_*`` are the targets the
#: seats' last actions set; ``holder_0`` / ``holder_1`` are 1 when that seat
#: holds the ball.
STATE_FIELDS: Final[tuple[str, ...]] = (
    "time_fraction",
    *(
        f"seat{s}_{name}"
        for s in (0, 1)
        for name in (
            "reach",
            "height",
            "grasp",
            "reach_vel",
            "height_vel",
            "x_m",
            "z_m",
            "vx_m_s",
            "vz_m_s",
            "target_reach",
            "target_height",
            "target_grasp",
        )
    ),
    "ball_x_m",
    "ball_z_m",
    "ball_vx_m_s",
    "ball_vz_m_s",
    "ball_spin_rad_s",
    "holder_0",
    "holder_1",
    "ball_on_floor",
)

#: Index of each field in the state vector.
STATE_INDEX: Final[dict[str, int]] = {name: i for i, name in enumerate(STATE_FIELDS)}

#: Bounds of the state's world quantities; values beyond them are clipped.
HEIGHT_BOUND_M: Final[float] = 5.0
HAND_SPEED_BOUND_M_S: Final[float] = 5.0
BALL_SPEED_BOUND_M_S: Final[float] = 20.0
SPIN_BOUND_RAD_S: Final[float] = 500.0


def state_bounds(config: WorldConfig) -> tuple[np.ndarray, np.ndarray]:
    """Return the (low, high) float32 bounds of the state vector of a world.

    Positions lie between the walls (``±seat_distance_m``) and from a little
    below the floor's lowest point to :data:`HEIGHT_BOUND_M`; postures,
    targets, flags and ``time_fraction`` in [0, 1].
    """
    low = np.zeros(len(STATE_FIELDS), dtype=np.float32)
    high = np.ones(len(STATE_FIELDS), dtype=np.float32)
    d = config.seat_distance_m
    for name, i in STATE_INDEX.items():
        if name.endswith(("reach_vel", "height_vel")):
            low[i], high[i] = -HAND_VEL_BOUND, HAND_VEL_BOUND
        elif name.endswith("x_m"):
            low[i], high[i] = -d, d
        elif name.endswith("z_m"):
            low[i], high[i] = -0.2, HEIGHT_BOUND_M
        elif name.startswith("seat") and name.endswith("_m_s"):
            low[i], high[i] = -HAND_SPEED_BOUND_M_S, HAND_SPEED_BOUND_M_S
        elif name.endswith("_m_s"):
            low[i], high[i] = -BALL_SPEED_BOUND_M_S, BALL_SPEED_BOUND_M_S
        elif name == "ball_spin_rad_s":
            low[i], high[i] = -SPIN_BOUND_RAD_S, SPIN_BOUND_RAD_S
    return low, high


def state_vector(
    state: WorldState,
    targets: np.ndarray | Sequence[Sequence[float]],
    time_fraction: float,
    config: WorldConfig,
) -> np.ndarray:
    """The global state vector (:data:`STATE_FIELDS`) of a world state, clipped to its bounds.

    Args:
        state: The world's state.
        targets: The seats' current targets, shape (2, 3).
        time_fraction: Share of the episode gone, in [0, 1].
        config: The world (for the bounds).
    """
    values = [float(time_fraction)]
    for s in (0, 1):
        values += [*state.posture[s], *state.posture_vel[s]]
        values += [*state.hand_pos_m[s], *state.hand_vel_m_s[s], *targets[s]]
    values += [*state.ball_pos_m, *state.ball_vel_m_s, float(state.ball_spin_rad_s)]
    values += [float(state.holder == 0), float(state.holder == 1), float(state.ball_on_floor)]
    low, high = state_bounds(config)
    vector: np.ndarray = np.clip(np.array(values), low, high).astype(np.float32)
    return vector

"""Who can sit in a seat: the contract, the registry, the baselines.

Owns the :class:`~cocreate_ma.players.contracts.Player` contract
(:mod:`.contracts`), the lookup of player names, ``module:attr`` plugins and
entry points (:mod:`.registry`) and the baseline players (:mod:`.baselines`).
May import :mod:`cocreate_ma.world` only. What a
partner's author needs is re-exported here.
"""

from cocreate_ma.players.contracts import (
    CountsDecisions,
    Decision,
    DeclaresInfoFields,
    HasConfig,
    LiveSeat,
    Player,
    Step,
    TakesSnapshots,
    UsesWorld,
)
from cocreate_ma.players.registry import PlayerError, player_factory
from cocreate_ma.world.observation import View

__all__ = [
    "CountsDecisions",
    "Decision",
    "DeclaresInfoFields",
    "HasConfig",
    "LiveSeat",
    "Player",
    "PlayerError",
    "Step",
    "TakesSnapshots",
    "UsesWorld",
    "View",
    "player_factory",
]

"""Who can sit in a seat: the contract, the registry, the baselines.

Owns the :class:`~cocreate_ma.players.contracts.Player` contract
(:mod:`.contracts`), the lookup of player names, ``module:attr`` plugins and
entry points (:mod:`.registry`) and the baseline players (:mod:`.baselines`).
May import :mod:`cocreate_ma.world` and :mod:`cocreate_ma.record`.
"""

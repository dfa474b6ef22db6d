"""The PettingZoo environment: two seats around the world.

Owns :class:`~cocreate_ma.environment.parallel.CoCreationEnv` (the
ParallelEnv), its AEC form (:mod:`.aec`), what its ``render()`` shows
(:mod:`.display`) and the optional rewards for RL users (:mod:`.rewards`).
May import :mod:`cocreate_ma.world` only; it never knows who sits in a seat.
"""

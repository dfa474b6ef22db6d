"""The PettingZoo environment: two seats around the world.

Owns :class:`~cocreate_ma.environment.parallel.CoCreationEnv` (the
ParallelEnv and its AEC form) and the optional rewards for RL users
(:mod:`.rewards`). May import :mod:`cocreate_ma.world` only; it never knows
who sits in a seat.
"""

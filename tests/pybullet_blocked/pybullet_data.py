"""A pybullet_data that cannot be imported: the fast subset's guard (COCREATE_BLOCK_PYBULLET=1)."""

raise ImportError(
    "pybullet_data is blocked (COCREATE_BLOCK_PYBULLET=1, the fast subset): "
    "a test that needs the physics or runs a session is marked slow"
)

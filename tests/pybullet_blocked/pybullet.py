"""A pybullet that cannot be imported: the fast subset's guard (COCREATE_BLOCK_PYBULLET=1)."""

raise ImportError(
    "pybullet is blocked (COCREATE_BLOCK_PYBULLET=1, the fast subset): "
    "a test that needs the physics or runs a session is marked slow"
)

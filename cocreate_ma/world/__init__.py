"""The physical world of two seats and a ball, in the sagittal plane.

Owns the pybullet facade (:mod:`.physics` and the bodies it builds,
:mod:`.bodies`: the only modules that import pybullet), every physical
parameter and the floor geometry (:mod:`.config`), the physical state as
plain data (:mod:`.state`), the symbolic events read from it
(:mod:`.events`), a seat's ego-centric view of it (:mod:`.observation`) and
the one renderer of a state (:mod:`.render`, its geometry
:mod:`.side_view`) and the one window that shows its frames
(:mod:`.window`). Imports nothing else of cocreate_ma but
:mod:`cocreate_ma.fpenv`. This ``__init__`` imports nothing, so that players
read the observation's fields without loading pybullet.
"""

"""What the records say: where co-creation stops, and the measures.

Owns the funnel of the paper's phases (:mod:`.diagnose`, printed by
:mod:`.funnel_table`) and the shared measures (:mod:`.measures`). The game
detectors are :mod:`cocreate_ma.games`. Reads records; never runs physics.
May import :mod:`cocreate_ma.games`, :mod:`cocreate_ma.session` and below.
"""

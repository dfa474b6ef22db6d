"""What the records say: where co-creation stops.

Owns the funnel of the paper's phases (:mod:`.diagnose`, printed by
:mod:`.funnel_table`) and the ball in play (:mod:`.ball_play`). The game
detectors are :mod:`cocreate_ma.games`, the measures of a record's actions
:mod:`cocreate_ma.record.measures`. Reads records; never runs physics. May
import :mod:`cocreate_ma.games`, :mod:`cocreate_ma.session` and below.
"""

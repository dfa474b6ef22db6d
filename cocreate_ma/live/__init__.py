"""A person in a seat, and watching a record again.

Owns the input mapping (:mod:`.input_map`), the person as a player
(:mod:`.person`), ``cocreate play`` (:mod:`.play`, :mod:`.play_session`,
:mod:`.play_window`) and ``cocreate replay`` (:mod:`.viewer`). May import
:mod:`cocreate_ma.reports` and below.
"""

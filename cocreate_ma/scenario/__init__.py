"""Scenario files: TOML in, frozen and checked specifications out.

Owns the specification and its lookup by name or path (:mod:`.spec`) and
every check of a file with the did-you-mean messages (:mod:`.checks`). May
import :mod:`cocreate_ma.players`, :mod:`cocreate_ma.environment` and below.
"""

"""The records of a session on disk and how to read them.

Owns the trajectory (Parquet + JSON sidecar, :mod:`.trajectory`; its
columns' schema and encoding, :mod:`.schema`), its crash-safe writer
(:mod:`.writer`) and the resuming of an interrupted one (:mod:`.resume`),
the per-decision snapshots (:mod:`.decisions`), the Arrow column helpers
(:mod:`.arrow_columns`), the provenance every sidecar carries
(:mod:`.provenance`) and the measures of a record's actions
(:mod:`.measures`). May import :mod:`cocreate_ma.world`,
:mod:`cocreate_ma.fpenv` and the player contracts
(:mod:`cocreate_ma.players.contracts`: what a player may offer a record).
"""

"""Many sessions: sweeps over seeds and cells, and the bundled studies.

Owns the sessions on a process pool or Dask (:mod:`.sweep`), the one runner
of a study's sessions (:mod:`.runner`), the study directory with
results.jsonl and resume (:mod:`.results`), the progress line
(:mod:`.progress`) and the studies built on them (:mod:`.study`,
:mod:`.cocreation`, :mod:`.paper_study`). May import
:mod:`cocreate_ma.analysis` and below.
"""

"""What a run or a study shows: summaries, figures, reports.

Owns a run's summary, games table and video (:mod:`.run_summary`), the
figures (:mod:`.plots`) and the paper study's report (:mod:`.report`, written
by :mod:`.paper_report`). May import :mod:`cocreate_ma.studies` and below.
"""

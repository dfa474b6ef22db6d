"""What a run or a study shows: summaries, figures, reports.

Owns a run's summary, games table and video (:mod:`.run_summary`), the
figures (:mod:`.plots`) and every study's one report (:mod:`.study_report`,
its markdown and HTML in :mod:`.report`). May import :mod:`cocreate_ma.studies`
and below.
"""

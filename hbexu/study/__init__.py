"""Parameter studies: many independent runs of a scenario, on any ``concurrent.futures.Executor`` (Dask).

Data flow: study file -> :class:`Study` (validated cases, each a complete configuration with a hash id)
-> :func:`run_study` on an executor (each case is one call of a picklable case function returning its
``results.json`` document; written as soon as it finishes) -> table (CSV, Parquet), plots, ``report.md``; :mod:`hbexu.study_record` reads a finished study back
(for :mod:`hbexu.report`, which shows it as a section).
"""

from hbexu.lazy import lazy_attributes

#: the public names by the module that holds them, imported on first use (:mod:`hbexu.lazy`)
_SOURCES = {
    "hbexu.study.cases": ("run_pedestrian_van_case",),
    "hbexu.study.definition": ("Case", "Parameter", "Range", "Study", "case_id", "load_study", "study_from_mapping"),
    "hbexu.study.executors": ("dask_executor",),
    "hbexu.study.report": ("study_report", "write_study_report"),
    "hbexu.study.runner": ("CaseEvent", "StudySummary", "run_study"),
    "hbexu.study.table": ("study_table",),
    "hbexu.study_record": ("StudyOverview", "StudyTable", "read_table_csv", "study_overview"),
}
__getattr__, __dir__, __all__ = lazy_attributes(__name__, _SOURCES)

"""Parameter studies: many independent runs of a scenario, on any ``concurrent.futures.Executor`` (Dask).

Data flow: study file -> :class:`Study` (validated cases, each a complete configuration with a hash id)
-> :func:`run_study` on an executor (each case is one call of a picklable case function returning its
``results.json`` document; written as soon as it finishes) -> table (CSV, Parquet), plots, ``report.md``; :mod:`hbexu.study_record` reads a finished study back
(for :mod:`hbexu.report`, which shows it as a section).
"""

from hbexu.lazy import lazy_attributes

#: each public name and the module that holds it, imported on first use (:mod:`hbexu.lazy`)
_SOURCES = {
    "Case": "hbexu.study.definition", "CaseEvent": "hbexu.study.runner", "Parameter": "hbexu.study.definition",
    "Range": "hbexu.study.definition", "Study": "hbexu.study.definition", "StudyOverview": "hbexu.study_record",
    "StudySummary": "hbexu.study.runner", "StudyTable": "hbexu.study_record", "case_id": "hbexu.study.definition",
    "dask_executor": "hbexu.study.executors", "load_study": "hbexu.study.definition",
    "read_table_csv": "hbexu.study_record", "run_pedestrian_van_case": "hbexu.study.cases",
    "run_study": "hbexu.study.runner", "study_from_mapping": "hbexu.study.definition",
    "study_overview": "hbexu.study_record", "study_report": "hbexu.study.report", "study_table": "hbexu.study.table",
    "write_study_report": "hbexu.study.report",
}
__all__ = sorted(_SOURCES)
__getattr__, __dir__ = lazy_attributes(__name__, _SOURCES)

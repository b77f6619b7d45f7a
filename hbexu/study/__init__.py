"""Parameter studies: many independent runs of a scenario, on any ``concurrent.futures.Executor`` (Dask).

Data flow: study file -> :class:`Study` (validated cases, each a complete configuration with a hash id)
-> :func:`run_study` on an executor (each case is one call of a picklable case function returning its
``results.json`` document; written as soon as it finishes) -> table (CSV, Parquet), plots, ``report.md``; :mod:`hbexu.study_record` reads a finished study back
(for :mod:`hbexu.report`, which shows it as a section).
"""

from hbexu.study.cases import run_pedestrian_van_case
from hbexu.study.definition import Case, Parameter, Range, Study, case_id, load_study, study_from_mapping
from hbexu.study.executors import dask_executor
from hbexu.study.report import study_report, write_study_report
from hbexu.study.runner import CaseEvent, StudySummary, run_study
from hbexu.study.table import study_table
from hbexu.study_record import StudyOverview, StudyTable, read_table_csv, study_overview

__all__ = [
    "Case", "CaseEvent", "Parameter", "Range", "Study", "StudySummary", "StudyTable", "case_id", "dask_executor",
    "load_study", "read_table_csv", "run_pedestrian_van_case", "run_study", "study_from_mapping", "study_report",
    "study_overview", "study_table", "write_study_report", "StudyOverview",
]

"""What a study directory holds, as :mod:`hbexu.study` writes it and :mod:`hbexu.report` reads it: the study
table ``results.csv`` (:class:`StudyTable`), the overview of ``study.json`` and ``results.csv`` that both the
study's ``report.md`` and a section of ``hbexu report`` show (:func:`study_overview`), and the name and
criteria of an uncertainty study's ``uncertainty.json``.

The report reads a study through this module only, never through the code that runs it.
"""

from __future__ import annotations

import csv
import io
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from hbexu.errors import HbexuInputError

#: the summary of an uncertainty study, in its folder
UNCERTAINTY_FILE = "uncertainty.json"
#: the criteria an uncertainty study summarises: results.json key, title, unit, scale to the unit
UNCERTAINTY_CRITERIA: tuple[tuple[str, str, str, float], ...] = (
    ("head_acceleration_peak_cfc1000_g", "head peak, CFC 1000", "g", 1.0),
    ("head_acceleration_peak_cfc1000_time_on_experiment_clock_s", "time of the head peak", "ms", 1e3),
    ("hic15", "HIC15", "", 1.0),
    ("head_impact_time_s", "head impact time after first contact", "ms", 1e3),
    ("head_impact_speed_m_s", "head impact speed relative to the van", "m/s", 1.0),
    ("head_strike_height_m", "head strike height", "m", 1.0),
    ("head_strike_wrap_around_distance_m", "head wrap-around distance", "m", 1.0),
    ("projection_speed_ratio_to_impact_speed", "projection speed / van impact speed", "", 1.0),
)

#: written by the study runner, not criteria of the case
CASE_KEYS = ("case_id", "status", "failure_kind", "error")


@dataclass(frozen=True)
class StudyTable:
    """Rows of plain values (numbers, strings, None) under ``columns``."""

    columns: tuple[str, ...]
    rows: tuple[tuple[Any, ...], ...]

    def column(self, name: str) -> tuple[Any, ...]:
        """The values of one column, in case order."""
        index = self.columns.index(name)
        return tuple(row[index] for row in self.rows)


def table_csv(table: StudyTable) -> str:
    """CSV text of the table (empty fields for missing values; floats to full precision)."""
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(table.columns)
    writer.writerows([["" if value is None else repr(value) if isinstance(value, float) else value
                       for value in row] for row in table.rows])
    return buffer.getvalue()

def read_table_csv(path: str | Path) -> StudyTable:
    """Read ``results.csv`` back: numbers as float, empty fields as None, other fields as strings."""
    with open(path, newline="", encoding="utf-8") as stream:
        reader = csv.reader(stream)
        columns = tuple(next(reader))
        rows = tuple(tuple(_parse(field, name in CASE_KEYS) for name, field in zip(columns, row)) for row in reader)
    return StudyTable(columns, rows)


def _parse(field: str, text: bool) -> Any:
    if field == "":
        return None
    if text:
        return field
    try:
        return float(field)
    except ValueError:
        return field


#: (column, title, decimals) of the criteria shown; all of them, and more, are in results.csv
REPORT_CRITERIA = (("head_acceleration_peak_cfc1000_g", "head peak CFC 1000 [g]", 1),
                   ("head_acceleration_peak_g", "head peak raw [g]", 1),
                   ("hic15", "HIC15", 0), ("hic36", "HIC36", 0),
                   ("head_3ms_clip_g", "3 ms clip [g]", 1),
                   ("head_impact_time_s", "head impact time [s]", 4))
#: a failed case's error is cut to this length in the table (its results.json holds all of it)
ERROR_CHARACTERS = 120


@dataclass(frozen=True)
class StudyOverview:
    """What a report shows of a study.

    Attributes
    ----------
    title : str
    facts : tuple of str
        Short lines: the varied parameters and sampling, the case counts, the last run's timing.
    parameters : tuple of str
        Varied parameter names (table columns after the case id).
    criteria : tuple of (str, str, int)
        ``REPORT_CRITERIA`` present in the table.
    rows : tuple of dict
        Per case: ``case_id``, ``status``, ``error`` and the parameter and criteria columns (None when empty).
    plots : tuple of Path
        The study's plots (``DIR/plots/*.png``).
    """

    title: str
    facts: tuple[str, ...]
    parameters: tuple[str, ...]
    criteria: tuple[tuple[str, str, int], ...]
    rows: tuple[dict[str, Any], ...]
    plots: tuple[Path, ...]


def study_overview(out_dir: str | Path) -> StudyOverview:
    """Read the overview of the finished study in ``out_dir`` (written by :func:`hbexu.study.run_study`)."""
    out = Path(out_dir)
    if not (out / "study.json").is_file() or not (out / "results.csv").is_file():
        raise HbexuInputError(f"{out} holds no study.json and results.csv (not a finished hbexu study)")
    try:
        return _overview(out)
    except (KeyError, TypeError, AttributeError, ValueError, StopIteration) as error:
        if isinstance(error, HbexuInputError):
            raise
        raise HbexuInputError(f"{out}: study.json or results.csv is not a readable hbexu study record "
                              f"({type(error).__name__}: {error})") from None


def _overview(out: Path) -> StudyOverview:
    from hbexu.files import read_json_object, read_text_file

    study = read_json_object(out / "study.json", "study record")
    read_text_file(out / "results.csv", "study table")  # a clear error for an unreadable or non-UTF-8 table
    table = read_table_csv(out / "results.csv")
    statuses = table.column("status")
    varied = ", ".join(name + (f" ({path})" if path != name else "") for name, path in study["parameters"].items())
    sampling = ", ".join(f"{k} {v}" for k, v in study["sampling"].items() if k != "method")
    facts = [f"varied: {varied}; sampling: {study['sampling']['method']}" + (f", {sampling}" if sampling else ""),
             f"cases: {len(statuses)}, completed {statuses.count('completed')}, failed {statuses.count('failed')}"
             + (f", missing {statuses.count('missing')}" if "missing" in statuses else "")]
    finished = [run for run in study.get("runs", []) if run.get("status") == "finished"]
    if finished:
        run = finished[-1]
        facts.append(f"last run: {run['started']}, {run['cases_computed']} case(s) computed in "
                     f"{run['wall_time_s']:.1f} s on {run['executor']}")
    keep = ("case_id", "status", "error", *study["parameters"], *(c[0] for c in REPORT_CRITERIA))
    rows = tuple({k: v for k, v in zip(table.columns, row) if k in keep} for row in table.rows)
    return StudyOverview(f"Parameter study: {study['scenario']['name']}", tuple(facts), tuple(study["parameters"]),
                         tuple(c for c in REPORT_CRITERIA if c[0] in table.columns), rows,
                         tuple(sorted((out / "plots").glob("*.png"))))


def case_status(row: dict[str, Any]) -> str:
    """A case's status for a table: ``completed``, or ``failed: <error>`` (cut to :data:`ERROR_CHARACTERS`)."""
    if row["status"] != "failed":
        return row["status"]
    return f"failed: {(row['error'] or '')[:ERROR_CHARACTERS]}"

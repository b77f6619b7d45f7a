"""A finished parameter study as a section of ``hbexu report``, read from its directory
(:func:`hbexu.study_record.study_overview`; the study's own ``report.md`` shows the same overview)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from hbexu.report.blocks import Figure, Paragraph, Section, Table, Value
from hbexu.study_record import case_status, study_overview


def study_section(out_dir: str | Path, key: str = "study") -> Section:
    """The overview of the study in ``out_dir``: facts as paragraphs, the table of criteria (numbers as
    ``Value`` cells keyed ``cases.<case id>.<column>``), and one figure per plot (named ``study_<parameter>``)."""
    overview = study_overview(out_dir)

    def cell(row: dict[str, Any], column: str, decimals: int | None) -> Any:
        value = row[column]
        if isinstance(value, float):
            return Value(f"cases.{row['case_id']}.{column}", value, decimals=decimals)
        return "" if value is None else str(value)

    header = ("case", *overview.parameters, *(title for _, title, _ in overview.criteria), "status")
    rows = tuple((row["case_id"], *(cell(row, p, None) for p in overview.parameters),
                  *(cell(row, c, d) for c, _, d in overview.criteria), case_status(row)) for row in overview.rows)
    table = Table("Cases of the study", header, rows, wrap=(len(header) - 1,),
                  note="All criteria of every case are in results.csv (and results.parquet).")
    figures = tuple(Figure(f"study_{plot.stem}", f"Head peak acceleration and HIC15 against {plot.stem}.",
                           plot.read_bytes()) for plot in overview.plots)
    return Section(key, overview.title, (*(Paragraph(fact) for fact in overview.facts), table, *figures))

"""A finished study as ``DIR/report.md``: the overview of :func:`hbexu.study_record.study_overview` in
Markdown (:func:`hbexu.report.study_section.study_section` shows the same overview in ``hbexu report``).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from hbexu.results import atomic_write_bytes
from hbexu.study_record import case_status, study_overview


def _markdown_cell(value: Any, decimals: int | None = None) -> str:
    if value is None:
        return ""
    text = f"{value:.{decimals}f}" if decimals is not None and isinstance(value, float) else str(value)
    return text.replace("|", "\\|").replace("\n", " ")


def study_report(out_dir: str | Path) -> str:
    """The overview of the study in ``out_dir`` as Markdown (plots linked relative to ``out_dir``)."""
    overview = study_overview(out_dir)
    header = ["case", *overview.parameters, *(title for _, title, _ in overview.criteria), "status"]
    lines = [f"## {overview.title}", "", *(f"- {fact}" for fact in overview.facts), "",
             "| " + " | ".join(header) + " |", "|---" * len(header) + "|"]
    for row in overview.rows:
        cells = [row["case_id"], *(_markdown_cell(row[p]) for p in overview.parameters),
                 *(_markdown_cell(row[c], d) for c, _, d in overview.criteria), _markdown_cell(case_status(row))]
        lines.append("| " + " | ".join(cells) + " |")
    lines.append("")
    lines += [f"![{plot.stem}]({plot.relative_to(Path(out_dir)).as_posix()})" for plot in overview.plots]
    return "\n".join(lines) + "\n"


def write_study_report(out_dir: str | Path) -> Path:
    """Write :func:`study_report` to ``out_dir/report.md``; returns its path."""
    path = Path(out_dir) / "report.md"
    atomic_write_bytes(path, study_report(out_dir).encode())
    return path

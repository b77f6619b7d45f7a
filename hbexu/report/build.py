"""Building a report from a result directory and writing ``report.html`` and ``report.pdf``."""

from __future__ import annotations

import datetime
from dataclasses import dataclass, field
from pathlib import Path
from typing import Sequence

from hbexu.report.blocks import Figure, Section
from hbexu.report.data import ReportData, load_report_data

HTML_FILE, PDF_FILE = "report.html", "report.pdf"
TITLE = "Pedestrian-van impact: validation of the hbexu human body model"


@dataclass(frozen=True)
class Report:
    """A built report, not yet written.

    Attributes
    ----------
    sections : tuple of Section
        Content in reading order.
    figures : tuple of Figure
        Every figure, in the order made.
    html : str
        The self-contained HTML document (the one source of both).
    pdf : bytes
        The PDF document: the HTML printed by WeasyPrint.
    pdf_pages : tuple of str
        Per PDF page, the section it starts in.
    """

    sections: tuple[Section, ...] = field(repr=False)
    figures: tuple[Figure, ...] = field(repr=False)
    html: str = field(repr=False)
    pdf: bytes = field(repr=False)
    pdf_pages: tuple[str, ...]


@dataclass(frozen=True)
class ReportFiles:
    """What :func:`write_report` wrote: the HTML and PDF files, and the figure PNGs when asked for."""

    html: Path
    pdf: Path
    figures: tuple[Path, ...] = ()


def make_figures(data: ReportData) -> tuple[Figure, ...]:
    """Every figure of the report: the matplotlib plots and the Exudyn renders."""
    from hbexu.report.figures import PLOTS
    from hbexu.report.images import rendered_figures

    plots = (plot(data) for plot in PLOTS)
    return rendered_figures(data) + tuple(figure for figure in plots if figure is not None)  # None: not this run's


def _title(data: ReportData) -> str:
    if data.get("scenario") == "pedestrian-van":
        return TITLE
    return f"Pedestrian-vehicle impact: {data.vehicle_description}"


def _subtitle(data: ReportData) -> str:
    configuration = data.get("configuration")
    return (f"{data.subject.name}, struck on the {data.struck_side} side at {configuration['vehicle']['speed_kmh']:g} km/h "
            f"by {data.vehicle_description}" + (" (the validation case of the paper)" if data.references_apply else ""))


def build_report(result_dir: str | Path, figures: Sequence[Figure] | None = None,
                 generated: datetime.datetime | None = None, studies: Sequence[str | Path] = (),
                 uncertainty: str | Path | None = None) -> Report:
    """Build the report of a pedestrian scenario's result directory (see :func:`load_report_data`).

    Parameters
    ----------
    result_dir : path
        Written by ``hbexu simulate pedestrian-van`` (or ``pedestrian-vehicle``).
    figures : sequence of Figure, optional
        Figures made before (by name); by default :func:`make_figures` makes them (renders with Exudyn).
    generated : datetime, optional
        Time stamp printed in the footer; now (UTC) by default.
    studies : sequence of path
        Parameter-study directories written by ``hbexu sweep``, each added as a section.
    uncertainty : path, optional
        An uncertainty-study directory written by ``hbexu uncertainty``, added as a section after the
        validation.
    """
    from hbexu import __version__
    from hbexu.report.html import report_html
    from hbexu.report.pdf import report_pdf
    from hbexu.report.sections import build_sections

    data = load_report_data(result_dir)
    from hbexu.report.uncertainty import read_uncertainty

    study = read_uncertainty(uncertainty) if uncertainty is not None else None  # before the slow figures
    made = tuple(figures) if figures is not None else make_figures(data)
    sections = build_sections(data, made)
    if study is not None:
        sections = _with_uncertainty(sections, data, study)
    if studies:
        from hbexu.report.study_section import study_section

        sections = tuple(sections) + tuple(study_section(d, key=f"study-{i}") for i, d in enumerate(studies))
    stamp = (generated or datetime.datetime.now(datetime.timezone.utc)).strftime("%Y-%m-%d %H:%M UTC")
    generator = f"hbexu {__version__}"
    footer = f"{generator} report, generated {stamp}"
    subtitle = _subtitle(data)
    html = report_html(sections, _title(data), subtitle, footer, generator)
    layout = report_pdf(html)
    placed = {figure.name: figure for section in sections for figure in section.figures()}
    return Report(sections, tuple({**{f.name: f for f in made}, **placed}.values()), html, layout.pdf,
                  layout.page_sections)


def _with_uncertainty(sections: Sequence[Section], data: ReportData, summary: dict) -> tuple[Section, ...]:
    """``sections`` with the uncertainty study's section after the validation."""
    from hbexu.report.uncertainty import uncertainty_section

    head = data.channels["head_acceleration_cfc1000_resultant_g"]
    # drawn on the experiment's clock, as the band: its origin lies experiment_time_origin_s from T0
    section = uncertainty_section(summary, (head.time_s - data.get("experiment_time_origin_s"), head.values))
    keys = [s.key for s in sections]
    at = keys.index("validation") + 1 if "validation" in keys else len(keys)
    return (*sections[:at], section, *sections[at:])


def write_report(report: Report, out_dir: str | Path, *, figures: bool = False) -> ReportFiles:
    """Write ``report.html`` and ``report.pdf`` (and with ``figures`` each figure as ``<name>.png``, an
    animation as ``<name>.gif``) atomically."""
    from hbexu.files import atomic_write_bytes, output_dir

    directory = output_dir(out_dir, "report folder")
    written = []
    if figures:
        for figure in report.figures:
            path = directory / figure.file_name
            atomic_write_bytes(path, figure.image)
            written.append(path)
    atomic_write_bytes(directory / PDF_FILE, report.pdf)
    atomic_write_bytes(directory / HTML_FILE, report.html.encode("utf-8"))
    return ReportFiles(directory / HTML_FILE, directory / PDF_FILE, tuple(written))

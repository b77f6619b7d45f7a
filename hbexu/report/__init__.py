"""The validation report: ``report.html`` (self-contained) and ``report.pdf`` from a result directory.

Data flow: result directory -> :class:`ReportData` (read once) -> figures (matplotlib plots, Exudyn renders)
-> :class:`Section` objects (one function per section, :data:`~hbexu.report.sections.SECTIONS`) -> one HTML
document (Jinja2 templates in ``hbexu/report/templates``) -> the PDF, that document printed by WeasyPrint.

>>> from hbexu.report import build_report, write_report
>>> files = write_report(build_report("out/pedestrian-van"), "out/pedestrian-van")  # doctest: +SKIP
"""

from hbexu.lazy import lazy_attributes

#: the public names by the module that holds them, imported on first use (:mod:`hbexu.lazy`)
_SOURCES = {
    "hbexu.report.blocks": ("Figure", "Paragraph", "Section", "Table", "Value"),
    "hbexu.report.build": ("HTML_FILE", "PDF_FILE", "Report", "ReportFiles", "build_report", "make_figures",
        "write_report"),
    "hbexu.report.command": ("add_report_command",),
    "hbexu.report.data": ("KeyInstant", "ReportData", "load_report_data"),
    "hbexu.report.sections": ("SECTIONS", "build_sections"),
}
__getattr__, __dir__, __all__ = lazy_attributes(__name__, _SOURCES)

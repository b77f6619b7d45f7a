"""The validation report: ``report.html`` (self-contained) and ``report.pdf`` from a result directory.

Data flow: result directory -> :class:`ReportData` (read once) -> figures (matplotlib plots, Exudyn renders)
-> :class:`Section` objects (one function per section, :data:`~hbexu.report.sections.SECTIONS`) -> one HTML
document (Jinja2 templates in ``hbexu/report/templates``) -> the PDF, that document printed by WeasyPrint.

>>> from hbexu.report import build_report, write_report
>>> files = write_report(build_report("out/pedestrian-van"), "out/pedestrian-van")  # doctest: +SKIP
"""

from hbexu.lazy import lazy_attributes

#: each public name and the module that holds it, imported on first use (:mod:`hbexu.lazy`)
_SOURCES = {
    "Figure": "hbexu.report.blocks", "HTML_FILE": "hbexu.report.build", "KeyInstant": "hbexu.report.data",
    "PDF_FILE": "hbexu.report.build", "Paragraph": "hbexu.report.blocks", "Report": "hbexu.report.build",
    "ReportData": "hbexu.report.data", "ReportFiles": "hbexu.report.build", "SECTIONS": "hbexu.report.sections",
    "Section": "hbexu.report.blocks", "Table": "hbexu.report.blocks", "Value": "hbexu.report.blocks",
    "add_report_command": "hbexu.report.command", "build_report": "hbexu.report.build",
    "build_sections": "hbexu.report.sections", "load_report_data": "hbexu.report.data",
    "make_figures": "hbexu.report.build", "write_report": "hbexu.report.build",
}
__all__ = sorted(_SOURCES)
__getattr__, __dir__ = lazy_attributes(__name__, _SOURCES)

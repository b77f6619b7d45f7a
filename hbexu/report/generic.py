"""The report of a registered scenario that has no report of its own (:mod:`hbexu.scenarios.registry`,
``reported=False``): every number of its ``results.json``, a plot of every channel, its configuration and the
library versions — the same HTML and PDF as the pedestrian report, from the same blocks."""

from __future__ import annotations

import datetime
from pathlib import Path
from typing import Any

import numpy as np

from hbexu.errors import HbexuInputError
from hbexu.report.blocks import Figure, Section, Table, Value

#: keys of results.json that are no result of the run
META_KEYS = {"scenario", "status", "configuration", "versions", "files"}


def _numbers(results: dict[str, Any]) -> Table:
    rows = tuple((key, (Value(key, value, 1.0, None),)) for key, value in results.items()
                 if key not in META_KEYS and isinstance(value, (int, float)) and not isinstance(value, bool))
    words = tuple((key, str(value)) for key, value in results.items()
                  if key not in META_KEYS and isinstance(value, str))
    return Table("Results (results.json)", ("quantity", "value"), rows + words)


def _channel_figure(channel: Any) -> Figure:
    from hbexu.report.figures import plotted_figure

    def draw(figure: Any) -> None:
        axes = figure.subplots()
        values = np.asarray(channel.values).reshape(len(channel.time_s), -1)
        for column in range(values.shape[1]):
            axes.plot(channel.time_s, values[:, column], lw=1.2, label="xyz"[column] if values.shape[1] == 3 else None)
        axes.set_xlabel("time [s]")
        axes.set_ylabel(f"{channel.name} [{channel.unit}]")
        if values.shape[1] == 3:
            axes.legend(loc="upper left", bbox_to_anchor=(1.0, 1.0), frameon=False)

    return Figure(channel.name, f"Channel {channel.name} ({channel.unit}) against time.", plotted_figure(draw, 2.6))


def _configuration(results: dict[str, Any]) -> tuple[Table, ...]:
    tables = []
    for section, values in (results.get("configuration") or {}).items():
        if isinstance(values, dict):
            tables.append(Table(f"Configuration [{section}]", ("key", "value"),
                                tuple((key, str(value)) for key, value in values.items())))
    versions = results.get("versions") or {}
    tables.append(Table("Versions", ("library", "version"), tuple((k, str(v)) for k, v in versions.items())))
    return tuple(tables)


def build_generic_report(result_dir: str | Path, generated: datetime.datetime | None = None) -> Any:
    """The report (:class:`hbexu.report.build.Report`) of a completed result of a scenario without a report
    of its own."""
    from hbexu import __version__
    from hbexu.report.build import Report
    from hbexu.report.html import report_html
    from hbexu.report.pdf import report_pdf
    from hbexu.results import read_results

    directory = Path(result_dir)
    results, channels = read_results(directory, allow_failed=True)
    if results.get("status") != "completed":
        raise HbexuInputError(f"{directory}: the run did not complete ({results.get('error', 'no error recorded')}); "
                              f"a report needs a completed run")
    figures = tuple(_channel_figure(channel) for channel in channels.values())
    sections = (Section("results", "Results", (_numbers(results),), new_page=False),
                Section("channels", "Channels", figures),
                Section("run", "Run", _configuration(results)))
    stamp = (generated or datetime.datetime.now(datetime.timezone.utc)).strftime("%Y-%m-%d %H:%M UTC")
    generator = f"hbexu {__version__}"
    scenario = str(results.get("scenario"))
    html = report_html(sections, f"Scenario {scenario}", f"the result in {directory}", f"{generator} report, "
                       f"generated {stamp}", generator)
    layout = report_pdf(html)
    return Report(sections, figures, html, layout.pdf, layout.page_sections)

"""Plots of a study: head peak acceleration and HIC15 against each varied parameter (PNG, Agg renderer)."""

from __future__ import annotations

import io
import re
from pathlib import Path
from typing import Any

from hbexu.config import check_choice
from hbexu.results import atomic_write_bytes
from hbexu.study.definition import Study
from hbexu.study_record import StudyTable

#: (column, axis label) of the two panels
CRITERIA = (("head_acceleration_peak_cfc1000_g", "head resultant acceleration peak (CFC 1000), g"),
            ("hic15", "HIC15"))
#: more groups than this are drawn without a legend
MAX_LEGEND_ENTRIES = 10


#: a legend names the other parameters' values only for this many of them (more would not fit)
MAX_LEGEND_PARAMETERS = 3


def _positions(values: list) -> tuple[list[float], list[str] | None]:
    """x positions: the numbers themselves, or category indices (in first-seen order) for strings."""
    if all(isinstance(v, (int, float)) for v in values):
        return [float(v) for v in values], None
    categories = list(dict.fromkeys(str(v) for v in values))
    return [float(categories.index(str(v))) for v in values], categories


def prepare_plotting() -> None:
    """Import what :func:`plot_study` draws with (matplotlib's figure and Agg canvas: 0.45 s), ahead of it (the
    study runner calls this in a thread while the cases run)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg  # noqa: F401
    from matplotlib.figure import Figure  # noqa: F401


def plot_study(study: Study, table: StudyTable, plot_dir: str | Path) -> list[Path]:
    """One PNG per varied parameter, ``<parameter>.png`` (:func:`parameter_figure`); returns the paths."""
    directory = Path(plot_dir)
    directory.mkdir(parents=True, exist_ok=True)
    paths = []
    for parameter in study.parameters:
        buffer = io.BytesIO()
        parameter_figure(study, table, parameter.name).savefig(buffer, format="png", dpi=100)
        path = directory / f"{re.sub(r'[^A-Za-z0-9_.-]', '_', parameter.name)}.png"
        atomic_write_bytes(path, buffer.getvalue())
        paths.append(path)
    return paths


def parameter_figure(study: Study, table: StudyTable, name: str) -> Any:
    """The head resultant acceleration peak (CFC 1000, g) and HIC15 of every completed case against the varied
    parameter ``name`` (a matplotlib Figure on the Agg canvas).

    Cases that share the values of the other varied parameters are joined by a line (one line per
    combination, labelled with it while a legend fits); where no legend fits, the lone cases (every case of a
    random sample) are one set of points. Failed cases are left out (the title counts them).
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    names = tuple(p.name for p in study.parameters)
    check_choice(name, names, "the plotted parameter")
    parameter = study.parameters[names.index(name)]
    completed = [i for i, status in enumerate(table.column("status")) if status == "completed"]
    others = [p.name for p in study.parameters if p is not parameter]
    x, categories = _positions([table.column(parameter.name)[i] for i in completed])
    other_columns = [table.column(n) for n in others]
    groups: dict[tuple, list[int]] = {}
    for position, row in enumerate(completed):
        groups.setdefault(tuple(column[row] for column in other_columns), []).append(position)
    legend = bool(others) and 0 < len(groups) <= MAX_LEGEND_ENTRIES and len(others) <= MAX_LEGEND_PARAMETERS
    # one artist per lone case made a 100-sample study's 16 plots take 3.5-4.9 s instead of 2.1-2.9 s
    alone = [] if legend else sorted(members[0] for members in groups.values() if len(members) == 1)
    lines = [(key, members) for key, members in groups.items() if legend or len(members) > 1]
    figure = Figure(figsize=(9.0, 3.8), layout="constrained")
    FigureCanvasAgg(figure)
    panels = figure.subplots(1, len(CRITERIA))
    for axes, (column, label) in zip(panels, CRITERIA):
        if column in table.columns:
            values = table.column(column)
            for key, members in lines:
                members = sorted(members, key=x.__getitem__)
                axes.plot([x[m] for m in members], [values[completed[m]] for m in members],
                          "o-" if len(members) > 1 else "o",
                          label=", ".join(f"{n} = {v}" for n, v in zip(others, key)) or None)
            if alone:
                axes.plot([x[m] for m in alone], [values[completed[m]] for m in alone], "o", alpha=0.7)
        axes.set_ylabel(label)
        axes.set_xlabel(parameter.name if parameter.name == parameter.path else f"{parameter.name} ({parameter.path})")
        axes.grid(True, alpha=0.3)
        if categories is not None:
            axes.set_xticks(range(len(categories)), categories)
    if legend:
        panels[0].legend(fontsize="small")
    failed = len(table.rows) - len(completed)
    figure.suptitle(f"{study.scenario}: {len(completed)} completed case(s)"
                    + (f"; {failed} failed or missing, not shown" if failed else ""))
    return figure

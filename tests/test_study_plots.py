"""A study's parameter plots: what each panel draws for a grid and for a random sample (no simulation)."""

from __future__ import annotations

import random

import pytest

from hbexu import HbexuInputError
from hbexu.study import study_from_mapping
from hbexu.study.plots import CRITERIA, parameter_figure, plot_study
from hbexu.study_record import StudyTable


def table_of(study, failed=()):
    """Made-up criteria for the study's cases (the plots only read the table); ``failed`` case indices have none."""
    names = [p.name for p in study.parameters]
    rows = []
    for index, case in enumerate(study.cases):
        values = dict(case.values)
        done = index not in failed
        rows.append((case.case_id, "completed" if done else "failed", *[values[n] for n in names],
                     300.0 + index if done else None, 1000.0 + 10 * index if done else None))
    return StudyTable(("case_id", "status", *names, *(column for column, _ in CRITERIA)), tuple(rows))


def drawn(figure):
    """Per panel: (number of line artists, the y values of all of them, legend shown)."""
    return [(len(axes.lines), sorted(float(y) for line in axes.lines for y in line.get_ydata()),
             axes.get_legend() is not None) for axes in figure.axes]


def test_a_grid_keeps_one_labelled_line_per_combination_of_the_others():
    study = study_from_mapping({"scenario": {"name": "pedestrian-van"},
                                "vary": {"speed_kmh": [20, 28, 36], "pedestrian.struck_side": ["left", "right"]}})
    table = table_of(study)
    (lines, heads, legend), (_, hics, _) = drawn(parameter_figure(study, table, "speed_kmh"))
    assert lines == 2 and legend
    assert heads == sorted(table.column(CRITERIA[0][0])) and hics == sorted(table.column(CRITERIA[1][0]))


def test_a_random_sample_is_one_set_of_points_holding_every_completed_case(tmp_path):
    rng = random.Random(3)
    study = study_from_mapping({"scenario": {"name": "pedestrian-van"}, "sampling": {"method": "list"},
                                "vary": {"speed_kmh": [rng.uniform(20, 36) for _ in range(40)],
                                         "pedestrian.mass_kg": [rng.uniform(50, 100) for _ in range(40)]}})
    table = table_of(study, failed={5, 17})
    completed = [v for v, s in zip(table.column(CRITERIA[0][0]), table.column("status")) if s == "completed"]
    for parameter in study.parameters:
        figure = parameter_figure(study, table, parameter.name)
        (lines, heads, legend), _ = drawn(figure)
        assert (lines, legend) == (1, False) and heads == sorted(completed)
        assert "38 completed case(s); 2 failed" in figure.texts[0].get_text()
    paths = plot_study(study, table, tmp_path)
    assert [p.name for p in paths] == ["speed_kmh.png", "pedestrian.mass_kg.png"]
    assert all(p.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" for p in paths)


def test_a_parameter_the_study_does_not_vary_is_named_with_those_it_does():
    study = study_from_mapping({"scenario": {"name": "pedestrian-van"}, "vary": {"speed_kmh": [20, 28]}})
    with pytest.raises(HbexuInputError, match=r"plotted parameter must be one of \['speed_kmh'\], got 'mass_kg'"):
        parameter_figure(study, table_of(study), "mass_kg")


@pytest.mark.filterwarnings("error")
def test_a_study_whose_cases_all_failed_draws_empty_panels_without_a_legend():
    study = study_from_mapping({"scenario": {"name": "pedestrian-van"},
                                "vary": {"speed_kmh": [20, 28, 36], "pedestrian.struck_side": ["left", "right"]}})
    figure = parameter_figure(study, table_of(study, failed=set(range(6))), "speed_kmh")
    assert [d[0] for d in drawn(figure)] == [0, 0] and not any(d[2] for d in drawn(figure))
    assert "0 completed case(s); 6 failed or missing, not shown" in figure.texts[0].get_text()

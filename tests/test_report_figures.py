"""What a reader of the report's plots must see: every curve (the raw head acceleration drawn above the
filtered one, the head force above the body force), legends outside the data, the HIC window as a band,
a zoom around the peak, times to 0.1 ms, and the references only for the validation case."""

from __future__ import annotations

import dataclasses
import json
import re
from types import MappingProxyType

import pytest

from hbexu.report import figures
from hbexu.report.data import load_report_data
from test_report import run_case

#: every drawing function of the report's plots, with the height its figure is made at (in)
DRAWINGS = {
    "head_acceleration": (figures.draw_head_acceleration, 3.9),
    "head_contact_force": (figures.draw_head_contact_force, 3.5),
    "trajectories": (figures.draw_trajectories, 4.6),
    "neck_trunk": (lambda d, f: figures.draw_angles(d, f, figures.NECK_TRUNK_PANELS), 5.6),
    "limbs": (lambda d, f: figures.draw_angles(d, f, figures.limb_panels(d)), 7.8),
    "loads": (figures.draw_loads, 3.6),
}


@pytest.fixture(scope="module")
def data(tmp_path_factory):
    return load_report_data(run_case(tmp_path_factory.mktemp("figures") / "run", "--end-time", "0.12"))


def drawn(name, data):
    draw, height = DRAWINGS[name]
    with figures.styled_figure(height) as figure:
        draw(data, figure)
        figure.canvas.draw()
    return figure


def lines_by_label(ax):
    return {line.get_label(): line for line in ax.get_lines()}


def legends(figure):
    return list(figure.legends) + [ax.get_legend() for ax in figure.axes if ax.get_legend() is not None]


def overlap(a, b):
    return a.x0 < b.x1 - 1 and b.x0 < a.x1 - 1 and a.y0 < b.y1 - 1 and b.y0 < a.y1 - 1


@pytest.mark.parametrize("name", sorted(DRAWINGS))
def test_legends_lie_outside_every_data_area(name, data):
    figure = drawn(name, data)
    renderer = figure.canvas.get_renderer()
    found = legends(figure)
    assert found, f"{name}: no legend"
    for legend in found:
        box = legend.get_window_extent(renderer)
        for ax in figure.axes:
            assert not overlap(box, ax.get_window_extent(renderer)), f"{name}: a legend covers the data of {ax.get_title()!r}"


def test_raw_curve_is_drawn_above_the_filtered_one_and_both_are_visible(data):
    figure = drawn("head_acceleration", data)
    for ax in figure.axes:
        lines = lines_by_label(ax)
        raw, filtered = lines["raw (unfiltered)"], lines["CFC 1000 (the validation signal)"]
        assert raw.get_zorder() > filtered.get_zorder()
        assert raw.get_linewidth() < 0.5 * filtered.get_linewidth(), "the filtered curve must show around the raw"
        assert raw.get_color() != filtered.get_color()


def test_the_zoom_shows_the_peak_and_the_hic_window_is_a_band(data):
    figure = drawn("head_acceleration", data)
    overview, zoom = figure.axes[:2]
    peak_ms = data.get("head_acceleration_peak_cfc1000_time_s") * 1000
    t1, t2 = data.get("hic15_t1_s") * 1000, data.get("hic15_t2_s") * 1000
    low, high = zoom.get_xlim()
    assert low < t1 < peak_ms < t2 < high and high - low < 30.0, "the zoom frames the peak and the HIC window"
    band = [p for p in zoom.patches if p.get_label().startswith("HIC15 window")]
    assert len(band) == 1
    width_px = band[0].get_window_extent(figure.canvas.get_renderer()).width
    assert width_px > 0.05 * zoom.get_window_extent().width, f"the HIC window is a hairline ({width_px:.0f} px)"
    start, end = (data.get(f"time_zero.simulation_{which}_time_s") * 1000 for which in ("start", "end"))
    assert start < 0.0, "the run starts before first vehicle contact (T0)"
    assert overview.get_xlim()[0] <= start and overview.get_xlim()[1] >= end - 0.1, "the whole run is shown"
    assert "from first vehicle contact" in overview.get_xlabel()


def test_head_force_is_drawn_above_the_body_force(data):
    figure = drawn("head_contact_force", data)
    overview = figure.axes[1]
    head = max(overview.get_lines(), key=lambda line: line.get_linewidth())
    body = next(line for line in overview.get_lines() if line.get_label().startswith("whole body"))
    assert head.get_zorder() > body.get_zorder() and head.get_color() != body.get_color()


def test_times_are_printed_to_a_tenth_of_a_millisecond(data):
    figure = drawn("head_acceleration", data)
    texts = [t.get_text() for legend in legends(figure) for t in legend.get_texts()]
    times = [m for text in texts for m in re.findall(r"(\d+\.\d+) ms", text)]
    assert times and all(len(m.split(".")[1]) == 1 for m in times), texts


def test_the_references_are_drawn_for_the_validation_case_only(data):
    labels = [t.get_text() for legend in legends(drawn("head_acceleration", data)) for t in legend.get_texts()]
    assert any(label.startswith("experiment") for label in labels)
    results = json.loads(json.dumps(dict(data.results)))
    results["configuration"]["vehicle"]["speed_kmh"] = 40.0
    faster = dataclasses.replace(data, results=MappingProxyType(results))
    labels = [t.get_text() for legend in legends(drawn("head_acceleration", faster)) for t in legend.get_texts()]
    assert not any(label.startswith(("experiment", "paper")) for label in labels), labels
    assert "validation case only" in figures.head_acceleration_figure(faster).caption

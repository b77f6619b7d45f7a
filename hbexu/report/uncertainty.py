"""The uncertainty study in the report: the prediction band of the head acceleration with the experiment on
it, a tornado chart of the inputs' rank correlations, and the table of percentiles.

Everything is drawn from an ``uncertainty.json`` (written by :mod:`hbexu.study.uncertainty`; its name and
criteria in :mod:`hbexu.study_record`) as a plain mapping; its
numbers appear as :class:`~hbexu.report.blocks.Value` cells keyed ``uncertainty.<path>``.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, Mapping

import numpy as np

from hbexu.report.blocks import Figure, Paragraph, Section, Table, Value, parameter_label
from hbexu.report.figures import EXPERIMENT_COLOUR, MODEL_COLOUR, PAPER_COLOUR, _ms, plotted_figure
from hbexu.study_record import UNCERTAINTY_CRITERIA, UNCERTAINTY_FILE

#: the criteria of the tornado chart (results.json keys) and their titles
TORNADO = (("head_acceleration_peak_cfc1000_g", "head peak"), ("head_impact_time_s", "head impact time"))
BAND_COLOUR = "#9dbbe3"
TORNADO_COLOURS = ("#1f4e8c", "#e08e0b")


def draw_band(summary: Mapping[str, Any], figure: Any, nominal: tuple[np.ndarray, np.ndarray] | None = None) -> None:
    """Left: the band on the simulation's time axis (the experiment's, the gap varied), with the experiment's
    and the paper's peaks; right: the band aligned at first vehicle contact (the shape without the time
    origin's uncertainty). ``nominal``: the validation run's CFC 1000 resultant (time s, g)."""
    from hbexu.scenarios.impact import reference_values

    references = reference_values()
    panels = figure.subplots(1, 2)
    for ax, key, title in ((panels[0], "simulation_time", "time from the start (the experiment's axis)"),
                           (panels[1], "from_first_vehicle_contact", "time from first vehicle contact")):
        band = summary["band"][key]
        if not band:
            ax.text(0.5, 0.5, "no curves", transform=ax.transAxes, ha="center")
            continue
        time_ms = _ms(np.array(band["time_s"]))
        ax.fill_between(time_ms, band["p05"], band["p95"], color=BAND_COLOUR, lw=0, label="5-95 % of the samples")
        ax.plot(time_ms, band["p50"], color=MODEL_COLOUR, lw=1.0, ls="--", label="median")
        if nominal is not None and key == "simulation_time":
            ax.plot(_ms(nominal[0]), nominal[1], color="black", lw=0.9, label="validation run")
        if key == "simulation_time":
            peak, when = summary["metrics"]["head_acceleration_peak_cfc1000_g"], \
                summary["metrics"]["head_acceleration_peak_cfc1000_time_on_experiment_clock_s"]
            if peak["n"]:
                ax.errorbar(_ms(when["p50"]), peak["p50"], xerr=[[_ms(when["p50"] - when["p05"])],
                                                                 [_ms(when["p95"] - when["p50"])]],
                            yerr=[[peak["p50"] - peak["p05"]], [peak["p95"] - peak["p50"]]], fmt="D",
                            color=MODEL_COLOUR, ms=4, capsize=3, lw=1.0, label="sampled peaks: median, 5-95 %")
            experiment, paper = references["experiment"], references["seed_simulation"]
            ax.plot(_ms(experiment["peak_time_s"]), experiment["peak_value"], "o", color=EXPERIMENT_COLOUR,
                    label="experiment's peak")
            ax.plot(_ms(paper["peak_time_s"]), paper["peak_value"], "s", color=PAPER_COLOUR,
                    label="paper's model's peak")
        ax.set(xlabel=f"{title} [ms]", ylabel="head CG acceleration, CFC 1000 [g]")
        window = summary["metrics"]["head_acceleration_peak_cfc1000_time_on_experiment_clock_s"
                                    if key == "simulation_time" else "head_impact_time_s"]
        if window["n"]:  # the strikes, with 30 ms either side
            ax.set_xlim(max(_ms(window["min"]) - 30.0, float(time_ms[0])), min(_ms(window["max"]) + 30.0,
                                                                              float(time_ms[-1])))
    handles, labels = panels[0].get_legend_handles_labels()
    figure.legend(handles, labels, loc="outside lower center", ncols=3, fontsize=6.8)


def draw_tornado(summary: Mapping[str, Any], figure: Any) -> None:
    """Spearman's rank correlation of every input with the head peak and the head impact time, inputs sorted
    by their largest effect."""
    correlations = summary["rank_correlations"]

    def strength(name: str) -> float:
        return max(abs(correlations[name].get(key) or 0.0) for key, _ in TORNADO)

    names = sorted(correlations, key=strength)
    ax = figure.subplots()
    positions = np.arange(len(names))
    height = 0.38
    for i, ((key, title), colour) in enumerate(zip(TORNADO, TORNADO_COLOURS)):
        values = [correlations[name].get(key) or 0.0 for name in names]
        ax.barh(positions + (i - 0.5) * height, values, height, color=colour, label=title)
    ax.set_yticks(positions, [parameter_label(name) for name in names], fontsize=6.8)
    ax.axvline(0.0, color="#555555", lw=0.8)
    ax.set(xlim=(-1, 1), xlabel="Spearman rank correlation with the input [-]")
    figure.legend(*ax.get_legend_handles_labels(), loc="outside lower center", ncols=2, fontsize=6.8)


def _band_png(summary: Mapping[str, Any], nominal: tuple[np.ndarray, np.ndarray] | None) -> bytes:
    return plotted_figure(lambda figure: draw_band(summary, figure, nominal), 3.4)


def _tornado_png(summary: Mapping[str, Any]) -> bytes:
    return plotted_figure(lambda figure: draw_tornado(summary, figure), 1.2 + 0.24 * len(summary["rank_correlations"]))


def read_uncertainty(folder: str | Path) -> dict[str, Any]:
    """The ``uncertainty.json`` of an uncertainty-study folder (written by ``hbexu uncertainty``)."""
    from hbexu.errors import HbexuInputError
    from hbexu.files import read_json_object

    path = Path(folder) / UNCERTAINTY_FILE
    if not path.is_file():
        raise HbexuInputError(f"--uncertainty: {path} does not exist (write it with hbexu uncertainty pedestrian-van)")
    return read_json_object(path, "uncertainty file")


def write_uncertainty_plots(summary: Mapping[str, Any], out: Path) -> tuple[Path, Path]:
    """``band.png`` and ``tornado.png`` of an uncertainty study into its folder."""
    from hbexu.files import atomic_write_bytes

    band, tornado = out / "band.png", out / "tornado.png"
    atomic_write_bytes(band, _band_png(summary, None))
    atomic_write_bytes(tornado, _tornado_png(summary))
    return band, tornado


def uncertainty_section(summary: Mapping[str, Any], nominal: tuple[np.ndarray, np.ndarray] | None = None) -> Section:
    """The report section of an uncertainty study (``nominal``: the report's run, drawn in the band)."""
    def value(path: str, scale: float = 1.0, decimals: int | None = 1, unit: str = "") -> Any:
        item: Any = summary
        for part in path.split("."):
            item = item[part]
        return "" if item is None else Value(f"uncertainty.{path}", float(item), scale, decimals, unit)

    rows = []
    for key, title, unit, scale in UNCERTAINTY_CRITERIA:
        decimals = 1 if scale != 1.0 or unit == "g" else (0 if key == "hic15" else 2)
        rows.append((title + (f" [{unit}]" if unit else ""),
                     *(value(f"metrics.{key}.{p}", scale, decimals) for p in ("p05", "p50", "p95", "mean")),
                     value(f"metrics.{key}.n", decimals=0)))
    experiment = summary["experiment"]
    facts = (f"{summary['completed']} of {summary['cases']} sampled cases completed (a Latin hypercube of "
             f"{summary['samples']} samples, seed {summary['seed']}) over {len(summary['parameters'])} uncertain "
             "inputs, each over its documented range (hbexu/data/uncertainty_pedestrian_van.toml). The calibrated "
             "values are not kept: the windscreen frame stiffness and the gap are sampled over their plausible "
             "ranges like every other input, so the band shows what the model predicts without the fit.")
    where = ("The experiment's peak (638.12 g) lies at the ", value("experiment.peak_percentile", decimals=0),
             "th percentile of the sampled peaks and its time (84.5 ms) at the ",
             value("experiment.time_percentile", decimals=0), "th percentile of the sampled peak times "
             "(the time mostly reflects the unknown time origin, the gap).")
    inputs = Table("Uncertain inputs", ("input", "distribution", "range", "source"),
                   tuple((p["name"], p["distribution"],
                          ", ".join(map(str, p["values"])) if "values" in p else f"{p['low']:g} to {p['high']:g}",
                          p["source"]) for p in summary["parameters"]), wrap=(3,))
    table = Table("Spread of the criteria", ("criterion", "5 %", "50 %", "95 %", "mean", "cases"), tuple(rows),
                  wrap=(0,), note="Percentiles over the completed cases (numpy, linear interpolation).")
    band = Figure("uncertainty_band", "Prediction band of the CFC 1000 resultant head acceleration: at each time "
                  "5-95 % of the sampled cases and their median (a band of narrow peaks at different times is lower "
                  "than the peaks themselves: the diamond gives the sampled peaks' median and 5-95 % in value and "
                  "time), the validation run, and the experiment's and the paper's peaks.",
                  _band_png(summary, nominal))
    tornado = Figure("uncertainty_tornado", "Which inputs drive the head peak and the head impact time: Spearman's "
                     "rank correlation over the sampled cases (choices by index).", _tornado_png(summary))
    return Section("uncertainty", "Uncertainty of the prediction",
                   (Paragraph(facts), Paragraph(where), band, table, tornado, inputs))

"""Calibration of the pedestrian-van case against the experiment (scipy.optimize).

Two things are fitted, each to its own target, and kept apart from everything reported as a prediction:

- the **time origin** (``initial_gap_m``): the experiment does not state when its clock starts; the body is
  held at rest until the van arrives, so the gap only shifts the whole event in time, and it is set exactly
  so that the CFC 1000 head peak comes at the experiment's peak time (one run, no search). That places the
  experiment's time origin at the start of the simulation: ``experiment_time_origin_s`` of ``results.json``,
  whose channels run from first vehicle contact (:mod:`hbexu.scenarios.time_zero`). The fit uses only the
  delay of the peak after the van's arrival, which does not depend on where time zero is;
- the **peak parameters** (``windscreen_frame_stiffness_N_per_m``: the data bound it only from below), fitted
  to the experiment's peak value within their plausible ranges: one parameter by a grid on a log scale over
  its range, refined twice around the best point (the peak wiggles by a few per cent between neighbouring
  stiffnesses, so a local search would stop at the first bump); several by Nelder-Mead. A fit that ends at
  an end of a range says so.

The peak of a sampled signal moves in steps of the sampling interval; for a smooth objective the
calibration uses the vertex of the parabola through the highest sample and its neighbours.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Sequence

import numpy as np

from hbexu.analysis import Channel
from hbexu.errors import HbexuInputError
from hbexu.scenarios.impact import head_acceleration_g, reference_values, simulate_pedestrian_van
from hbexu.scenarios.pedestrian_van import FIT_TABLE, KMH_TO_M_S, ImpactConfig, calibration_table

#: calibrated parameter -> configuration section holding it
PARAMETER_SECTIONS = {"windscreen_frame_stiffness_N_per_m": "vehicle", "initial_gap_m": "vehicle"}
#: the parameter that sets the time origin (fitted to the peak time, exactly)
TIME_ORIGIN = "initial_gap_m"
#: the grid over one peak parameter's range (log scale), and how many times it is refined around its best
GRID_POINTS = 9
GRID_REFINEMENTS = 2


def refined_peak(channel: Channel) -> tuple[float, float]:
    """Peak value and time of a scalar channel from the parabola through the highest three samples."""
    values, time_s = np.asarray(channel.values), channel.time_s
    i = int(np.clip(np.argmax(values), 1, len(values) - 2))
    left, centre, right = values[i - 1:i + 2]
    curvature = left - 2 * centre + right
    offset = 0.5 * (left - right) / curvature if curvature < 0 else 0.0
    step = time_s[i + 1] - time_s[i]
    return float(centre - 0.25 * (left - right) * offset), float(time_s[i] + offset * step)


def filtered_head_peak(config: ImpactConfig) -> tuple[float, float, float, dict[str, Any]]:
    """Refined CFC 1000 head peak (g), its time (s), the time the van arrives (the hold's release, s), both times
    from the run's time zero, and the metrics of one run."""
    result = simulate_pedestrian_van(config)
    if result.error:
        raise HbexuInputError(f"calibration run failed: {result.error}")
    value, time_s = refined_peak(head_acceleration_g(result.channels)[1].resultant())
    return value, time_s, float(result.metrics["hold_release_time_s"]), result.metrics


@dataclass(frozen=True)
class CalibrationResult:
    """Fitted parameter values, the peak they give, and the record of every run.

    Attributes
    ----------
    values : dict
        Fitted value of each parameter.
    peak_g, peak_time_s : float
        CFC 1000 head peak and its time with the fitted values.
    evaluations : int
        Simulation runs.
    history : list of dict
        Parameter values, peak and time of every run.
    at_bound : list of str
        Peak parameters whose fit stopped at an end of their plausible range.
    reported_peak_g, reported_peak_time_s : float
        The CFC 1000 head peak and time as ``simulate`` reports them (the highest sample) with the fitted values;
        the time on the experiment's clock (``head_acceleration_peak_cfc1000_time_on_experiment_clock_s``).
    """

    values: dict[str, float]
    peak_g: float
    peak_time_s: float
    evaluations: int
    history: list[dict[str, float]]
    at_bound: list[str]
    reported_peak_g: float
    reported_peak_time_s: float


def gap_for_contact_time(config: ImpactConfig, contact_time_s: float) -> float:
    """The initial gap (m) that the van closes in ``contact_time_s`` (x = v0 t - a t^2 / 2)."""
    v0, a = config.vehicle.speed_kmh * KMH_TO_M_S, config.vehicle.deceleration_m_s2
    return float(v0 * contact_time_s - 0.5 * a * contact_time_s**2)


def _grid_search(error: Callable[[np.ndarray], float], low: float, high: float, budget: int) -> float:
    """The point of [low, high] with the least error on a grid refined around its best point (at most
    ``budget`` evaluations; points already evaluated are not run again)."""
    known: dict[float, float] = {}
    points = np.linspace(low, high, GRID_POINTS)
    for _ in range(GRID_REFINEMENTS + 1):
        for x in points:
            key = round(float(x), 12)
            if key not in known and len(known) < budget:
                known[key] = error(np.array([x]))
        best = min(known, key=known.get)
        spacing = (points[1] - points[0]) if len(points) > 1 else 0.0
        points = np.clip(np.linspace(best - spacing, best + spacing, 5), low, high)
    return min(known, key=known.get)


def calibrate(config: ImpactConfig, parameters: Sequence[str] = tuple(PARAMETER_SECTIONS),
              max_evaluations: int = 40, progress: Callable[[str], None] | None = None) -> CalibrationResult:
    """Fit the peak parameters to the experiment's CFC 1000 head peak (bounded search, log scale) and then the
    time origin to its time (exactly); see the module docstring. Deterministic: the same model gives the
    same values."""
    from scipy.optimize import minimize

    table = calibration_table()
    unknown = [p for p in parameters if p not in PARAMETER_SECTIONS]
    if unknown or not parameters:
        raise HbexuInputError(f"calibration parameters must be among {list(PARAMETER_SECTIONS)}, got {list(parameters)}")
    experiment = reference_values()["experiment"]
    peak_parameters = [p for p in parameters if p != TIME_ORIGIN]
    if TIME_ORIGIN in parameters:
        # the search runs at a fixed gap, so that its result does not depend on the gap it starts from (the
        # first contact falls on the sample grid, which makes the peak jitter by a few tenths of a per cent
        # with the gap): calibrating the shipped model again lands on the shipped values
        entry = table[TIME_ORIGIN]
        config = config.replace(vehicle={TIME_ORIGIN: 0.5 * (entry["low"] + entry["high"])})
    history: list[dict[str, float]] = []

    def configured(values: dict[str, float]) -> ImpactConfig:
        changes: dict[str, dict[str, float]] = {}
        for name, value in values.items():
            changes.setdefault(PARAMETER_SECTIONS[name], {})[name] = float(value)
        return config.replace(**changes) if changes else config

    def evaluate(values: dict[str, float]) -> tuple[float, float, float, dict[str, Any]]:
        value_g, time_s, contact_s, metrics = filtered_head_peak(configured(values))
        history.append({**values, "peak_g": value_g, "peak_time_s": time_s})
        if progress:
            progress(f"  evaluation {len(history)}: " + ", ".join(f"{k} = {v:.6g}" for k, v in history[-1].items()))
        return value_g, time_s, contact_s, metrics

    fitted: dict[str, float] = {}
    at_bound: list[str] = []
    if peak_parameters:
        low = np.log([table[p]["low"] for p in peak_parameters])
        high = np.log([table[p]["high"] for p in peak_parameters])

        def peak_error(log_values: np.ndarray) -> float:
            values = dict(zip(peak_parameters, np.exp(np.clip(np.atleast_1d(log_values), low, high))))
            return abs(evaluate(values)[0] / experiment["peak_value"] - 1.0)

        budget = max(max_evaluations - (2 if TIME_ORIGIN in parameters else 0), 1)
        if len(peak_parameters) == 1:
            best = np.array([_grid_search(peak_error, low[0], high[0], budget)])
        else:
            start = np.log([getattr(getattr(config, PARAMETER_SECTIONS[p]), p) for p in peak_parameters])
            best = np.clip(minimize(peak_error, start, method="Nelder-Mead", options={"maxfev": budget}).x, low, high)
        fitted = dict(zip(peak_parameters, np.exp(best)))
        at_bound = [p for p, x, lo, hi in zip(peak_parameters, best, low, high) if min(x - lo, hi - x) < 1e-9]
    if TIME_ORIGIN in parameters:
        # the run with the fitted peak parameters tells how long after the van's arrival the peak comes; with the
        # experiment's clock starting at the start of the simulation, the van must arrive that long before its peak
        _, peak_time_s, contact_s, _ = evaluate(fitted)
        entry = table[TIME_ORIGIN]
        gap = gap_for_contact_time(config, experiment["peak_time_s"] - (peak_time_s - contact_s))
        fitted[TIME_ORIGIN] = float(np.clip(gap, entry["low"], entry["high"]))
        if fitted[TIME_ORIGIN] != gap:
            at_bound.append(TIME_ORIGIN)
    fitted = {name: float(f"{value:.6g}") for name, value in fitted.items()}  # as the file stores them
    value_g, time_s, _, metrics = evaluate(fitted)
    return CalibrationResult(values=fitted, peak_g=value_g, peak_time_s=time_s, evaluations=len(history),
                             history=history, at_bound=at_bound,
                             reported_peak_g=float(metrics["head_acceleration_peak_cfc1000_g"]),
                             reported_peak_time_s=float(metrics["head_acceleration_peak_cfc1000_time_on_experiment_clock_s"]))


def calibration_toml(result: CalibrationResult) -> str:
    """The calibration table with the fitted values, in the format of ``pedestrian_van_calibration.toml``."""
    table = calibration_table()
    lines = ["# Calibrated parameters of the pedestrian-van validation case (hbexu simulate pedestrian-van).",
             "# source: fitted by `hbexu calibrate pedestrian-van` (hbexu.scenarios.calibration): the peak parameters",
             "#   to the CFC 1000 resultant head-CG acceleration peak of the experiment of the seed paper (638.12 g,",
             "#   Kovanda et al. 2005 as reported there), by a grid search within their plausible ranges; the gap",
             "#   (the time origin) exactly to the experiment's peak time (0.084506 s). Each parameter states its",
             "#   plausible range and why. A fit is not a validation: these numbers were tuned to those two targets.",
             "#   The [fit] table records the targets and what the fitted model gives (regenerate this file",
             "#   with `hbexu calibrate pedestrian-van --out hbexu/data/pedestrian_van_calibration.toml` whenever",
             "#   the model changes: tests/test_calibration.py compares it with a fresh run).",
             "# units: SI (N/m, m, s); g for accelerations.", ""]
    for name, entry in table.items():
        value = result.values.get(name, entry["value"])
        lines += [f"[{name}]", f"value = {value:.6g}", f"low = {entry['low']:g}", f"high = {entry['high']:g}",
                  f"why = {_toml_string(entry['why'])}", ""]
    experiment = reference_values()["experiment"]
    fit = {"target_peak_g": experiment["peak_value"], "target_peak_time_s": experiment["peak_time_s"],
           "peak_g": result.reported_peak_g, "peak_time_s": result.reported_peak_time_s,
           "peak_residual_relative": result.reported_peak_g / experiment["peak_value"] - 1.0,
           "peak_time_residual_s": result.reported_peak_time_s - experiment["peak_time_s"]}
    peak = [name for name in result.values if name != TIME_ORIGIN]
    fitted = "; ".join(([f"{', '.join(peak)} to the peak value"] if peak else [])
                       + ([f"{TIME_ORIGIN} to the peak time"] if TIME_ORIGIN in result.values else []))
    lines += [f"[{FIT_TABLE}]", f"fitted = {_toml_string(fitted)}"]
    lines += [f"{key} = {value:.9g}" for key, value in fit.items()]
    lines += [f"runs = {result.evaluations}",
              "at_bound = [" + ", ".join(_toml_string(name) for name in result.at_bound) + "]", ""]
    return "\n".join(lines)


def _toml_string(text: str) -> str:
    return '"' + text.replace("\\", "\\\\").replace('"', '\\"') + '"'


def write_calibration(path: str | Path, result: CalibrationResult) -> Path:
    """Write the fitted table atomically."""
    from hbexu.results import atomic_write_bytes

    target = Path(path)
    target.parent.mkdir(parents=True, exist_ok=True)
    atomic_write_bytes(target, calibration_toml(result).encode())
    return target

"""The uncertainty study of the pedestrian-van case: every uncertain input sampled over its documented range,
the spread of the criteria, where the experiment falls in it, and which inputs drive it.

The inputs, each with its range, distribution and source, are data
(``hbexu/data/uncertainty_pedestrian_van.toml``); a Latin hypercube (``scipy.stats.qmc``, seeded) draws the
samples, and the cases run on the study engine (:func:`hbexu.study.runner.run_study`, Dask), so a study
resumes like a sweep. ``DIR/uncertainty.json`` holds:

- ``samples``, ``seed``, ``parameters`` (name, distribution, low, high or values, source);
- ``metrics``: per criterion ``p05``, ``p50``, ``p95``, ``mean``, ``min``, ``max``, ``n`` over the completed cases;
- ``experiment``: the percentiles at which the experiment's peak value and time fall (0-100);
- ``rank_correlations``: Spearman's rank correlation of each input with each criterion (choices by index);
- ``band``: the 5th, 50th and 95th percentile of the CFC 1000 resultant head acceleration at each time, on the
  simulation's time axis (the experiment's, with the gap varied) and aligned at first vehicle contact.
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Mapping, Sequence

import numpy as np

from hbexu.data import data_text
from hbexu.errors import HbexuInputError
from hbexu.study.definition import MAX_CASES, Study, resolve_parameter, study_from_mapping
from hbexu.study_record import UNCERTAINTY_CRITERIA, UNCERTAINTY_FILE

PARAMETER_FILE = "uncertainty_pedestrian_van.toml"
DISTRIBUTIONS = ("uniform", "log-uniform", "choice")
CURVE = "head_acceleration_cfc1000_resultant_g"
PERCENTILES = (5.0, 50.0, 95.0)


@dataclass(frozen=True)
class UncertainParameter:
    """An uncertain configuration entry: ``name`` (``section.key``), its distribution and source."""

    name: str
    section: str
    key: str
    distribution: str
    low: float | None
    high: float | None
    values: tuple[Any, ...]
    source: str

    def value(self, u: float) -> Any:
        """The value at the quantile ``u`` in [0, 1) of the distribution."""
        if self.distribution == "choice":
            return self.values[min(int(u * len(self.values)), len(self.values) - 1)]
        assert self.low is not None and self.high is not None
        if self.distribution == "log-uniform":
            return float(math.exp(math.log(self.low) + u * (math.log(self.high) - math.log(self.low))))
        return float(self.low + u * (self.high - self.low))

    def code(self, value: Any) -> float:
        """A number for rank correlations: the value, or a choice's index."""
        return float(self.values.index(value)) if self.distribution == "choice" else float(value)

    def as_dict(self) -> dict[str, Any]:
        entry: dict[str, Any] = {"name": self.name, "distribution": self.distribution}
        entry.update({"values": list(self.values)} if self.distribution == "choice" else
                     {"low": self.low, "high": self.high})
        return {**entry, "source": self.source}


def _parameter(entry: Mapping[str, Any], source: str) -> UncertainParameter:
    from hbexu.scenarios.pedestrian_van import ImpactConfig

    known = {"name", "distribution", "low", "high", "values", "source"}
    unknown = sorted(set(entry) - known)
    if unknown:
        raise HbexuInputError(f"{source}: unknown key(s) {unknown} in a [[parameter]]; allowed: {sorted(known)}")
    name = entry.get("name")
    if not isinstance(name, str):
        raise HbexuInputError(f"{source}: every [[parameter]] needs a name (\"section.key\"), got {name!r}")
    where = resolve_parameter(name, ImpactConfig())
    distribution = entry.get("distribution")
    if distribution not in DISTRIBUTIONS:
        raise HbexuInputError(f"{source}: {name}: distribution must be one of {list(DISTRIBUTIONS)}, got {distribution!r}")
    if not isinstance(entry.get("source"), str) or not entry["source"].strip():
        raise HbexuInputError(f"{source}: {name}: every parameter needs its source")
    if distribution == "choice":
        values = entry.get("values")
        if not isinstance(values, list) or not values or len(set(map(str, values))) != len(values):
            raise HbexuInputError(f"{source}: {name}: a choice needs a list of distinct values, got {values!r}")
        return UncertainParameter(name, where.section, where.key, distribution, None, None, tuple(values),
                                  entry["source"])
    low, high = entry.get("low"), entry.get("high")
    numbers = all(isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) for v in (low, high))
    if not numbers or not low < high or (distribution == "log-uniform" and low <= 0):
        raise HbexuInputError(f"{source}: {name}: {distribution} needs finite low < high"
                              f"{' > 0' if distribution == 'log-uniform' else ''}, got low = {low!r}, high = {high!r}")
    return UncertainParameter(name, where.section, where.key, distribution, float(low), float(high), (),
                              entry["source"])


def uncertain_parameters(text: str | None = None, source: str = PARAMETER_FILE) -> tuple[UncertainParameter, ...]:
    """The uncertain inputs of a parameter file (TOML text; default the shipped one), validated."""
    data = tomllib.loads(data_text(PARAMETER_FILE) if text is None else text)
    entries = data.get("parameter")
    if not isinstance(entries, list) or not entries or set(data) != {"parameter"}:
        raise HbexuInputError(f"{source}: expected [[parameter]] tables only, got {sorted(data)}")
    parameters = tuple(_parameter(entry, source) for entry in entries)
    names = [p.name for p in parameters]
    if len(set(names)) != len(names):
        raise HbexuInputError(f"{source}: parameters named more than once: "
                              f"{sorted({n for n in names if names.count(n) > 1})}")
    return parameters


def load_uncertain_parameters(path: str | Path) -> tuple[UncertainParameter, ...]:
    """:func:`uncertain_parameters` of a user's file."""
    from hbexu.files import read_text_file

    return uncertain_parameters(read_text_file(path, "uncertainty parameter file"), str(path))


def draw_samples(parameters: Sequence[UncertainParameter], samples: int, seed: int) -> list[tuple[Any, ...]]:
    """``samples`` rows of values, a Latin hypercube over the parameters (the same seed, the same rows)."""
    from scipy.stats import qmc

    from hbexu.config import check_count

    check_count(samples, "samples")
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise HbexuInputError(f"seed must be an integer >= 0, got {seed!r}")
    quantiles = qmc.LatinHypercube(d=len(parameters), seed=seed).random(samples)
    return [tuple(p.value(float(u)) for p, u in zip(parameters, row)) for row in quantiles]


def uncertainty_study(samples: int, seed: int = 0, parameters: Sequence[UncertainParameter] | None = None,
                      base: Mapping[str, Any] | None = None, max_cases: int = MAX_CASES) -> Study:
    """The cases of an uncertainty study: the validation case (``base``: configuration overrides of every
    case) with the sampled inputs."""
    chosen = tuple(parameters) if parameters is not None else uncertain_parameters()
    rows = draw_samples(chosen, samples, seed)
    vary = {p.name: [row[i] for row in rows] for i, p in enumerate(chosen)}
    return study_from_mapping({"scenario": {"name": "pedestrian-van"}, "base": dict(base or {}), "vary": vary,
                               "sampling": {"method": "list"}}, "uncertainty study", max_cases)


def _statistics(values: np.ndarray) -> dict[str, float | int | None]:
    if values.size == 0:
        return {"p05": None, "p50": None, "p95": None, "mean": None, "min": None, "max": None, "n": 0}
    p05, p50, p95 = np.percentile(values, PERCENTILES)
    return {"p05": float(p05), "p50": float(p50), "p95": float(p95), "mean": float(values.mean()),
            "min": float(values.min()), "max": float(values.max()), "n": int(values.size)}


def _band(documents: Sequence[Mapping[str, Any]], aligned: bool) -> dict[str, list[float]] | None:
    """Percentiles of the head curves at each time: from first vehicle contact (``aligned``, the curves' own time
    axis) or on the experiment's clock (its origin at the start of each simulation, ``experiment_time_origin_s``
    from first contact)."""
    curves = []
    for document in documents:
        curve = document.get("curves")
        if not curve:
            continue
        values = np.asarray(curve[CURVE], dtype=float)
        time_s = curve["time_start_s"] + curve["time_step_s"] * np.arange(values.size)
        if not aligned:
            time_s = time_s - document["experiment_time_origin_s"]
        curves.append((time_s, values))
    if not curves:
        return None
    step = min(float(np.diff(t[:2])[0]) for t, _ in curves)
    start, end = max(t[0] for t, _ in curves), min(t[-1] for t, _ in curves)
    grid = np.arange(start, end + 0.5 * step, step)
    stack = np.array([np.interp(grid, t, v) for t, v in curves])
    p05, p50, p95 = np.percentile(stack, PERCENTILES, axis=0)
    return {"time_s": [round(float(t), 7) for t in grid], "p05": [round(float(v), 3) for v in p05],
            "p50": [round(float(v), 3) for v in p50], "p95": [round(float(v), 3) for v in p95],
            "curves": len(curves)}


def summarise(study: Study, parameters: Sequence[UncertainParameter], out_dir: str | Path, samples: int,
              seed: int) -> dict[str, Any]:
    """The content of ``uncertainty.json`` from the case files of a finished study."""
    from scipy.stats import percentileofscore, spearmanr

    from hbexu.results import library_versions
    from hbexu.scenarios.impact import reference_values
    from hbexu.study.store import read_case

    pairs = [(case, read_case(out_dir, case, warn=False)) for case in study.cases]
    completed = [(case, doc) for case, doc in pairs if doc and doc.get("status") == "completed"]
    failed = {case.case_id: (doc or {}).get("error", "no result") for case, doc in pairs
              if not doc or doc.get("status") != "completed"}
    columns = {key: np.array([doc[key] if isinstance(doc.get(key), (int, float)) else np.nan for _, doc in completed],
                             dtype=float) for key, *_ in UNCERTAINTY_CRITERIA}
    metrics = {key: _statistics(values[np.isfinite(values)]) for key, values in columns.items()}
    experiment = reference_values()["experiment"]
    percentile = {}
    for name, key, reference in (("peak_percentile", "head_acceleration_peak_cfc1000_g", experiment["peak_value"]),
                                 ("time_percentile", "head_acceleration_peak_cfc1000_time_on_experiment_clock_s",
                                  experiment["peak_time_s"])):
        values = columns[key][np.isfinite(columns[key])]
        percentile[name] = float(percentileofscore(values, reference, kind="mean")) if values.size else None
    correlations: dict[str, dict[str, float | None]] = {}
    for parameter in parameters:
        x = np.array([parameter.code(dict(case.values)[parameter.name]) for case, _ in completed], dtype=float)
        row: dict[str, float | None] = {}
        for key, values in columns.items():
            keep = np.isfinite(values)
            if keep.sum() < 3 or np.ptp(x[keep]) == 0 or np.ptp(values[keep]) == 0:
                row[key] = None
                continue
            rho = spearmanr(x[keep], values[keep]).statistic
            row[key] = float(rho) if np.isfinite(rho) else None
        correlations[parameter.name] = row
    documents = [doc for _, doc in completed]
    return {"scenario": study.scenario, "samples": samples, "seed": seed, "sampling": "latin hypercube",
            "cases": len(study.cases), "completed": len(completed), "failed": failed,
            "parameters": [p.as_dict() for p in parameters],
            "metrics": metrics,
            "experiment": {"peak_value_g": experiment["peak_value"], "peak_time_s": experiment["peak_time_s"],
                           **percentile},
            "rank_correlations": correlations,
            "band": {"simulation_time": _band(documents, aligned=False),
                     "from_first_vehicle_contact": _band(documents, aligned=True)},
            "versions": library_versions()}


def write_uncertainty(out_dir: str | Path, summary: Mapping[str, Any]) -> Path:
    """Write ``uncertainty.json`` atomically; returns its path."""
    import json

    from hbexu.files import atomic_write_bytes

    path = Path(out_dir) / UNCERTAINTY_FILE
    atomic_write_bytes(path, (json.dumps(summary, indent=1, allow_nan=False) + "\n").encode())
    return path


@dataclass(frozen=True)
class UncertaintyRun:
    """What :func:`run_uncertainty` did: the study's summary and the files it wrote."""

    summary: Mapping[str, Any]
    computed: int
    resumed: int
    wall_time_s: float
    outputs: tuple[Path, ...]


def run_uncertainty(out_dir: str | Path, samples: int, seed: int = 0, executor: Any = None,
                    parameters: Sequence[UncertainParameter] | None = None, base: Mapping[str, Any] | None = None,
                    progress: Any = None) -> UncertaintyRun:
    """Run (or resume) an uncertainty study into ``out_dir``: the cases (``out_dir/cases``, the study table and
    plots as for a sweep), then ``uncertainty.json`` and its two plots (band and tornado)."""
    from hbexu.study.cases import run_scenario_case_with_curve
    from hbexu.study.runner import run_study
    from hbexu.report.uncertainty import write_uncertainty_plots

    chosen = tuple(parameters) if parameters is not None else uncertain_parameters()
    study = uncertainty_study(samples, seed, chosen, base)
    run = run_study(study, out_dir, executor, progress, case_function=run_scenario_case_with_curve)
    summary = summarise(study, chosen, out_dir, samples, seed)
    path = write_uncertainty(out_dir, summary)
    plots = write_uncertainty_plots(summary, Path(out_dir))
    return UncertaintyRun(summary, len(run.computed), len(run.resumed), run.wall_time_s,
                          (path, *plots, *run.outputs))

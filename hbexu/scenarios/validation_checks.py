"""Checks of the pedestrian-van case that nobody fitted, and how sharp the fit is.

- **Published figures** (``hbexu/data/pedestrian_kinematics_literature.toml``, each with its citation and
  whether its number was read in a source, derived, or from memory): with the calibrated values frozen, the
  case runs at impact speeds across the entries' ranges (20-40 km/h) and each figure is compared with the
  run at every speed inside its range; trends with the speed are checked as such.
- **Sensitivity at the nominal point**: the change of the CFC 1000 head peak and its time per change of each
  calibrated parameter (a finite difference; one-sided at the end of a range), so that a reader sees how
  much of the match the fit carries.
"""

from __future__ import annotations

import tomllib
from dataclasses import dataclass
from typing import Any, Callable, Mapping, Sequence

from hbexu.data import data_text
from hbexu.errors import HbexuInputError
from hbexu.scenarios.pedestrian_van import ImpactConfig, calibration_table

LITERATURE_FILE = "pedestrian_kinematics_literature.toml"
#: impact speeds run for the checks, besides the case's own, km/h
CHECK_SPEEDS_KMH = (20.0, 30.0, 40.0)
#: relative step of the sensitivity's finite differences
SENSITIVITY_STEP = 0.05
#: the peak time on the experiment's clock (the gap moves it; from first contact it does not move)
PEAK, PEAK_TIME = "head_acceleration_peak_cfc1000_g", "head_acceleration_peak_cfc1000_time_on_experiment_clock_s"


@dataclass(frozen=True)
class Check:
    """What hbexu compares with one literature entry: its quantity from a run's metrics, and how (``range``:
    inside [low, high]; ``upper``: at most ``high``; ``decreasing`` / ``increasing``: the trend over the
    speeds)."""

    entry: str
    quantity: str
    value: Callable[[Mapping[str, Any], ImpactConfig], float]
    kind: str = "range"
    note: str = ""


CHECKS: tuple[Check, ...] = (
    Check("flat_front_projection_speed_ratio", "projection speed / vehicle impact speed",
          lambda m, c: m["projection_speed_ratio_to_impact_speed"],
          note="for a real 1.5-3 t van; hbexu's van has a 10^7 kg imposed motion (plastic: 1.0)"),
    Check("wad_head_flat_front_derived", "head wrap-around distance / stature",
          lambda m, c: m["head_strike_wrap_around_distance_m"] / c.pedestrian.stature_m),
    Check("head_impact_speed_ratio_flat_front", "head impact speed relative to the vehicle / its impact speed",
          lambda m, c: m["head_impact_speed_m_s"] / m["projection_vehicle_impact_speed_m_s"]),
    Check("hit_suv_40kmh", "head impact time (from first contact) at most an SUV's",
          lambda m, c: m["head_impact_time_s"], kind="upper",
          note="a flat front strikes the torso at once and needs less wrap than an SUV: shorter"),
    Check("hit_speed_trend", "head impact time falls with the impact speed",
          lambda m, c: m["head_impact_time_s"], kind="decreasing"),
    Check("head_impact_speed_ratio_sedan", "head impact speed rises with the vehicle speed",
          lambda m, c: m["head_impact_speed_m_s"], kind="increasing",
          note="the published trend is linear in the vehicle speed (MADYMO study, any front)"),
)


def literature_entries() -> dict[str, dict[str, Any]]:
    """The entries of the literature file by id."""
    entries = tomllib.loads(data_text(LITERATURE_FILE)).get("entry", [])
    return {entry["id"]: entry for entry in entries}


def _status(entry: Mapping[str, Any]) -> str:
    if entry.get("derived"):
        return "derived"
    if entry.get("verified"):
        return "published, read"
    return str(entry.get("status", "from memory, not read"))


def compare(entry: Mapping[str, Any], check: Check, runs: Sequence[tuple[float, Mapping[str, Any], ImpactConfig]]
            ) -> list[dict[str, Any]]:
    """Rows of the literature table for one entry and the runs ``(speed km/h, metrics, config)``."""
    low_speed, high_speed = entry.get("speed_kmh_low", 0.0), entry.get("speed_kmh_high", 1e9)
    inside_speeds = sorted((speed, check.value(m, c)) for speed, m, c in runs if low_speed <= speed <= high_speed)
    base = {"id": check.entry, "quantity": check.quantity, "source": entry.get("source", ""),
            "status": _status(entry), "vehicle_type": entry.get("vehicle_type"), "note": check.note, "kind": check.kind}
    if check.kind in ("decreasing", "increasing"):
        values = [v for _, v in inside_speeds]
        steps = [b - a for a, b in zip(values, values[1:])]
        holds = len(values) >= 2 and all((s < 0) if check.kind == "decreasing" else (s > 0) for s in steps)
        return [{**base, "speeds_kmh": [s for s, _ in inside_speeds], "hbexu": values, "published": entry.get(
            "value_text", check.kind), "inside": bool(holds)}]
    if "high" not in entry or (check.kind == "range" and "low" not in entry):
        raise HbexuInputError(f"{LITERATURE_FILE}: entry {check.entry!r} has no low/high for a {check.kind} check")
    rows = []
    for speed, value in inside_speeds:
        low = entry.get("low") if check.kind == "range" else None
        inside = value <= entry["high"] and (low is None or value >= low)
        rows.append({**base, "speed_kmh": speed, "low": low, "high": entry["high"], "units": entry.get("units", ""),
                     "hbexu": float(value), "inside": bool(inside)})
    return rows


def literature_checks(config: ImpactConfig, metrics: Mapping[str, Any],
                      speeds_kmh: Sequence[float] = CHECK_SPEEDS_KMH,
                      progress: Callable[[str], None] | None = None) -> dict[str, Any]:
    """The literature table of a run (``metrics`` of ``config``) and of the same case at ``speeds_kmh``."""
    from hbexu.scenarios.impact import simulate_pedestrian_van

    runs = [(config.vehicle.speed_kmh, metrics, config)]
    failed = {}
    for speed in speeds_kmh:
        if speed == config.vehicle.speed_kmh:
            continue
        variant = config.replace(vehicle={"speed_kmh": float(speed)})
        result = simulate_pedestrian_van(variant)
        if progress:
            progress(f"  checks: {speed:g} km/h")
        if result.error:
            failed[f"{speed:g}"] = result.error
            continue
        runs.append((float(speed), result.metrics, variant))
    entries = literature_entries()
    missing = sorted({check.entry for check in CHECKS} - set(entries))
    if missing:
        raise HbexuInputError(f"{LITERATURE_FILE}: no entries {missing} (the checks of hbexu.scenarios.validation_checks)")
    rows = [row for check in CHECKS for row in compare(entries[check.entry], check, runs)]
    return {"speeds_kmh": sorted(speed for speed, _, _ in runs), "rows": rows, "failed_runs": failed,
            "inside": sum(row["inside"] for row in rows), "total": len(rows)}


def sensitivity(config: ImpactConfig, metrics: Mapping[str, Any], step: float = SENSITIVITY_STEP,
                progress: Callable[[str], None] | None = None) -> dict[str, Any]:
    """Finite differences of the head peak (g) and its time (s) with respect to each calibrated parameter at
    ``config`` (central where the range allows, else one-sided); per parameter the step, the two changes and
    the elasticity of the peak (relative change of the peak per relative change of the parameter)."""
    from hbexu.scenarios.impact import simulate_pedestrian_van

    result: dict[str, Any] = {}
    for name, entry in calibration_table().items():
        section = next(s for s, values in config.as_dict().items() if name in values)
        nominal = float(getattr(getattr(config, section), name))
        delta = step * (nominal if nominal != 0 else entry["high"] - entry["low"])
        points = [x for x in (nominal - delta, nominal + delta) if entry["low"] <= x <= entry["high"]]
        if not points:
            continue
        runs = {}
        for x in points:
            variant = simulate_pedestrian_van(config.replace(**{section: {name: x}}))
            if progress:
                progress(f"  sensitivity: {name} = {x:.6g}")
            if variant.error:
                raise HbexuInputError(f"sensitivity run {name} = {x:g} failed: {variant.error}")
            runs[x] = variant.metrics
        if len(points) == 2:
            (a, ma), (b, mb) = sorted(runs.items())
        else:
            (a, ma), (b, mb) = sorted([(points[0], runs[points[0]]), (nominal, metrics)])
        d_peak = (mb[PEAK] - ma[PEAK]) / (b - a)
        d_time = (mb[PEAK_TIME] - ma[PEAK_TIME]) / (b - a)
        result[name] = {"value": nominal, "step": float(b - a), "central": len(points) == 2,
                        "peak_g_per_unit": float(d_peak), "peak_time_s_per_unit": float(d_time),
                        "peak_elasticity": float(d_peak * nominal / metrics[PEAK]) if nominal else None,
                        "peak_g_at": {f"{a:.6g}": float(ma[PEAK]), f"{b:.6g}": float(mb[PEAK])}}
    return result

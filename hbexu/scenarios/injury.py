"""The injury criteria of a pedestrian-van run, from its channels (:mod:`hbexu.scenarios.outputs`), with the
constants and sources of ``injury_criteria.toml`` (its ``[use.*]`` tables say which constants hbexu takes).

- HIC15 with the NHTSA lognormal AIS2+ and AIS3+ curves; HIC36 with the Prasad-Mertz AIS2+, AIS3+ and AIS4+
  curves (no AIS4+ curve of HIC15 was found);
- Nij of the upper-neck axial force and flexion moment (CFC 600) with the Hybrid III 50th-male intercepts
  scaled to the subject (lambda = its length factor), and the Eppinger et al. AIS2+ / AIS3+ risks; the peak
  upper-neck tension, compression and shear (CFC 1000);
- BrIC of the head angular velocity (head J211 frame, CFC 60) with the averaged CSDM / MPS critical values and
  the MPS-based AIS1+ to AIS5+ risks;
- the knees' lateral bending moment (|Mx| of the lower leg's J211 frame) and lateral shear (|Fy|), CFC 600,
  against the human knee tolerance; the lumbar loads;
- the head's wrap-around distance (measured by :func:`hbexu.scenarios.checks.strike_point`).

Every value is a top-level number of ``results.json`` (so that studies tabulate it); ``injury_criteria`` holds,
per criterion, the keys of its values, the constants used and their sources.
"""

from __future__ import annotations

from typing import Any, Mapping

import numpy as np

from hbexu.analysis import Channel, cfc_filter
from hbexu.analysis.bric import bric, bric_critical_values
from hbexu.analysis.injury_data import criteria_entry, risk_curve
from hbexu.analysis.nij import nij, nij_intercepts


def _filtered(channels: Mapping[str, Channel], name: str, cfc: int) -> np.ndarray:
    return cfc_filter(channels[name], cfc).values


def _hic_risks(metrics: Mapping[str, Any]) -> tuple[dict[str, Any], dict[str, Any]]:
    use = criteria_entry("use.hic")
    values, curves = {}, []
    for name in use["hic15_risk"]:
        curve = risk_curve(f"hic.risk.{name}")
        key = f"hic15_{name.split('_')[0]}_risk"
        values[key] = curve.probability(metrics["hic15"])
        curves.append(curve.document())
    for level in use["hic36_risk_prasad_mertz"]:
        curve = risk_curve("hic.risk.prasad_mertz", level)
        key = f"hic36_{level}_risk_prasad_mertz"
        values[key] = curve.probability(metrics["hic36"])
        curves.append(curve.document())
    return values, {"values": ["hic15", "hic36", *values], "risk_curves": curves, "note": use["note"]}


def _nij(config: Any, channels: Mapping[str, Channel]) -> tuple[dict[str, Any], dict[str, Any]]:
    from hbexu.subject import make_subject

    use = criteria_entry("use.nij")
    cfc = int(use["filter_cfc"])
    length_ratio = make_subject(config.pedestrian.stature_m, config.pedestrian.mass_kg).length_factor
    intercepts = nij_intercepts(use["intercepts"], length_ratio)
    force = channels["upper_neck_force_j211"]
    moment = channels["upper_neck_moment_j211"]
    fz = force.with_values(_filtered(channels, "upper_neck_force_j211", cfc)[:, 2], name="upper neck Fz")
    my = moment.with_values(_filtered(channels, "upper_neck_moment_j211", cfc)[:, 1], name="upper neck My")
    result = nij(fz, my, intercepts)
    values: dict[str, Any] = {f"nij_{case}": getattr(result, case) for case in
                              ("tension_flexion", "tension_extension", "compression_flexion", "compression_extension")}
    values.update({"nij_max": result.maximum, "nij_max_load_case": result.load_case, "nij_max_time_s": result.time_s})
    curves = []
    for level in use["risk"]:
        curve = risk_curve(f"nij.risk.{level}")
        values[f"nij_{level}_risk"] = curve.probability(result.maximum)
        curves.append(curve.document())
    neck = _filtered(channels, "upper_neck_force_j211", 1000)
    limits = criteria_entry(criteria_entry("use.upper_neck")["peak_limits"])
    values.update({"upper_neck_tension_peak_N": float(max(neck[:, 2].max(), 0.0)),
                   "upper_neck_compression_peak_N": float(max(-neck[:, 2].min(), 0.0)),
                   "upper_neck_shear_peak_N": float(np.abs(neck[:, 0]).max()),
                   "upper_neck_lateral_shear_peak_N": float(np.abs(neck[:, 1]).max())})
    return values, {
        "values": [key for key in values if key.startswith(("nij", "upper_neck"))],
        "intercepts": intercepts.document(), "intercepts_published": use["intercepts"], "length_ratio": length_ratio,
        "scaling": use["scaling"], "scaling_source": use["scaling_source"], "reference_subject": use["reference_subject"],
        "filter_cfc": cfc, "filter_source": use["filter_source"], "moment_point": use["moment_point"],
        "risk_curves": curves, "peak_limits_hybrid3_50th_male_N": {"tension": limits["peak_tension_N"],
                                                                   "compression": limits["peak_compression_N"]},
        "peak_limits_note": criteria_entry("use.upper_neck")["note"],
        "source": criteria_entry("nij")["primary_sources"]}


def _bric(channels: Mapping[str, Channel]) -> tuple[dict[str, Any], dict[str, Any]]:
    use = criteria_entry("use.bric")
    cfc = int(use["filter_cfc"])
    velocity = channels["head_angular_velocity_j211"]
    result = bric(velocity.with_values(_filtered(channels, "head_angular_velocity_j211", cfc)),
                  bric_critical_values(use["critical_values"]))
    values: dict[str, Any] = {"bric": result.value}
    values.update({f"bric_w{axis}_peak_rad_s": peak for axis, peak in zip("xyz", result.peaks_rad_s)})
    curves = []
    for level in use["risk_levels"]:
        curve = risk_curve(f"bric.risk.{use['risk_curves']}", level)
        values[f"bric_{level}_risk"] = curve.probability(result.value)
        curves.append(curve.document())
    return values, {"values": list(values), "critical_rad_s": list(result.critical_rad_s),
                    "critical_values": use["critical_values"], "input": use["input"], "filter_cfc": cfc,
                    "filter_source": use["filter_source"], "filter_verified": use["filter_verified"],
                    "risk_curves": curves, "source": criteria_entry("bric")["source"]}


def _legs_and_lumbar(channels: Mapping[str, Channel]) -> tuple[dict[str, Any], dict[str, Any]]:
    use = criteria_entry("use.knee")
    tolerance = criteria_entry(use["tolerance"])
    values: dict[str, Any] = {}
    for side in ("right", "left"):
        moment = _filtered(channels, f"{side}_knee_moment_j211", 600)
        force = _filtered(channels, f"{side}_knee_force_j211", 600)
        values[f"{side}_knee_bending_moment_peak_Nm"] = float(np.abs(moment[:, 0]).max())
        values[f"{side}_knee_shear_force_peak_N"] = float(np.abs(force[:, 1]).max())
    values["knee_bending_moment_peak_Nm"] = max(values["right_knee_bending_moment_peak_Nm"],
                                                values["left_knee_bending_moment_peak_Nm"])
    values["knee_bending_moment_ratio_to_tolerance"] = (values["knee_bending_moment_peak_Nm"] /
                                                        tolerance["knee_lateral_bending_moment_Nm"])
    lumbar_force = _filtered(channels, "lumbar_force_j211", 600)
    lumbar_moment = _filtered(channels, "lumbar_moment_j211", 600)
    values["lumbar_axial_force_peak_N"] = float(np.abs(lumbar_force[:, 2]).max())
    values["lumbar_shear_force_peak_N"] = float(np.linalg.norm(lumbar_force[:, :2], axis=1).max())
    values["lumbar_moment_peak_Nm"] = float(np.linalg.norm(lumbar_moment, axis=1).max())
    knee = {"values": [key for key in values if "knee" in key], "bending_moment": use["bending_moment"],
            "shear_force": use["shear_force"], "filter_cfc": 600,
            "tolerance_Nm": tolerance["knee_lateral_bending_moment_Nm"],
            "tolerance_literature_Nm": [tolerance["knee_lateral_bending_moment_literature_Nm_low"],
                                        tolerance["knee_lateral_bending_moment_literature_Nm_high"]],
            "tolerance_source": tolerance["source"], "tolerance_verified": tolerance["verified"],
            "shear_tolerance_kN": [criteria_entry("leg.human.knee_kajzer")["shear_force_kN_low"],
                                   criteria_entry("leg.human.knee_kajzer")["shear_force_kN_high"]],
            "shear_tolerance_source": criteria_entry("leg.human.knee_kajzer")["source"],
            "shear_tolerance_verified": False}
    lumbar = {"values": [key for key in values if key.startswith("lumbar")], "filter_cfc": 600,
              "note": "reported, no criterion applied"}
    return values, {"knee": knee, "lumbar": lumbar}


def injury_metrics(config: Any, channels: Mapping[str, Channel], metrics: Mapping[str, Any]) -> dict[str, Any]:
    """The criteria of the module docstring (JSON-ready), from the run's channels and its head metrics
    (``hic15``, ``hic36``, the strike point)."""
    values: dict[str, Any] = {}
    described: dict[str, Any] = {}
    for name, (found, description) in (("hic", _hic_risks(metrics)), ("nij", _nij(config, channels)),
                                        ("bric", _bric(channels))):
        values.update(found)
        described[name] = description
    found, description = _legs_and_lumbar(channels)
    values.update(found)
    described.update(description)
    described["wad"] = {"values": ["head_strike_wrap_around_distance_m"],
                        "definition": criteria_entry("use.wad")["definition"]}
    values["injury_criteria"] = described
    return values

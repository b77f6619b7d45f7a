"""The report's sections, one function each, from :class:`~hbexu.report.data.ReportData`.

:data:`SECTIONS` lists them in reading order; :func:`build_sections` makes them. A section function returns a
:class:`~hbexu.report.blocks.Section`; numbers from ``results.json`` enter as
:class:`~hbexu.report.blocks.Value` (through :meth:`ReportData.value`), so both writers print them alike.
The rendered figures are passed in, so that this module needs neither matplotlib nor Exudyn.
"""

from __future__ import annotations

import re
from typing import Any, Callable, Mapping, Sequence

import numpy as np

from hbexu.analysis import STANDARD_GRAVITY_M_PER_S2 as G_M_S2
from hbexu.report.blocks import Block, Figure, Paragraph, Section, Table, Text, Value, parameter_label
from hbexu.report.data import ReportData
from hbexu.report.injury_section import injury_section

MS = 1000.0  # s -> ms
MM = 1000.0  # m -> mm
PERCENT = 100.0
DATA_FILES = (
    "gebod_50th_male_segments.csv", "gebod_50th_male_joints.csv", "joint_limits.csv", "postures.csv",
    "contact_spheres.csv", "contact_body_regions.csv", "contact_regions.toml", "van_flat_front.toml",
    "validation_pedestrian_van.toml", "pedestrian_van_calibration.toml", "self_contact.csv",
    "pedestrian_kinematics_literature.toml", "uncertainty_pedestrian_van.toml", "mesh_axes.csv", "mesh_sections.csv",
    "injury_criteria.toml",
)


def _figure(figures: Mapping[str, Figure], name: str) -> Figure:
    if name not in figures:
        raise KeyError(f"report figure {name!r} was not made; made: {sorted(figures)}")
    return figures[name]


def _ms(data: ReportData, key: str, decimals: int = 1, signed: bool = False) -> Value:
    """A time in ms, to 0.1 ms by default: the channels' sample interval."""
    return data.value(key, MS, decimals, "ms", signed)


def _g(data: ReportData, key: str) -> Value:
    return data.value(key, 1.0, 2, "g")


def _percent(data: ReportData, key: str) -> Value:
    return data.value(key, PERCENT, 2, "%", signed=True)


def _reference_rows(data: ReportData) -> list[tuple[Text, ...]]:
    """The experiment's and the paper's peaks and hbexu's errors against them (the validation case only)."""
    return [
        ("Experiment (Kovanda et al. 2005, as reported by the paper)",
         (_g(data, "reference_experiment_peak_g"), " at ", _ms(data, "reference_experiment_peak_time_s"))),
        ("hbexu against the experiment" + (" (fit residual)" if _fitted(data) else ""),
         (_percent(data, "peak_cfc1000_error_vs_experiment_relative"), " peak, ",
          _ms(data, "peak_cfc1000_time_error_vs_experiment_s", signed=True), " time")),
        ("The paper's ADAMS model",
         (_g(data, "reference_seed_simulation_peak_g"), " at ", _ms(data, "reference_seed_simulation_peak_time_s"))),
        ("hbexu against the paper's model",
         (_percent(data, "peak_cfc1000_error_vs_seed_simulation_relative"), " peak, ",
          _ms(data, "peak_cfc1000_time_error_vs_seed_simulation_s", signed=True), " time")),
    ]


def _fitted(data: ReportData) -> bool:
    """Whether the run's errors against the experiment are the calibration's residuals."""
    return data.references_apply and data.has("calibration.as_calibrated") and bool(data.get("calibration.as_calibrated"))


def _fit_paragraph(data: ReportData) -> Paragraph | None:
    """What was fitted to what, in words (the first page)."""
    if not _fitted(data):
        return None
    bound = data.get("calibration.fit.at_bound")
    text: list[Text] = [
        "What is fitted and what is predicted. Two parameters were calibrated against the experiment: the "
        "windscreen frame stiffness to its peak value and the initial gap (the experiment's unstated time origin) "
        "to its peak time (hbexu calibrate pedestrian-van). The errors against the experiment are therefore the "
        "residuals of that fit, not a validation: the time matches by construction, and the peak stays ",
        data.value("calibration.fit.peak_residual_relative", PERCENT, 1, "%", signed=True), " off"]
    text.append(f" with the {', '.join(parameter_label(name) for name in bound)} at the end of its plausible range, "
                "so within the data the model cannot reach the experiment's peak." if bound else ".")
    text.append(" What nobody tuned is compared with published figures in the validation section; the spread "
                "over every uncertain input is what hbexu uncertainty pedestrian-van computes (its section, when "
                "the report is built with --uncertainty).")
    return Paragraph(tuple(text))


def summary_section(data: ReportData, figures: Mapping[str, Figure]) -> Section:
    """The case in one paragraph and the headline numbers."""
    rows: list[tuple[Text, ...]] = [
        ("Head CG acceleration peak, CFC 1000 (hbexu)",
         (_g(data, "head_acceleration_peak_cfc1000_g"), " at ", _ms(data, "head_acceleration_peak_cfc1000_time_s")))]
    if data.references_apply:
        rows += _reference_rows(data)
    rows += [("HIC15", (data.value("hic15", decimals=0),))]
    if data.has("convergence.peak_change_relative"):
        verdict = "within 2 %" if data.get("convergence.converged_within_2_percent") else "NOT within 2 %"
        rows.append(("Half time step changes the peak by",
                     (_percent(data, "convergence.peak_change_relative"), " and its time by ",
                      _percent(data, "convergence.peak_time_change_relative"), f" ({verdict})")))
    else:
        rows.append(("Step-size convergence", "not checked (run with --convergence)"))
    if data.has("unit_plausibility_deformation_estimate_m"):
        rows.append(("Head + vehicle deformation implied by the peak in g",
                     (data.value("unit_plausibility_deformation_estimate_m", MM, 2, "mm"),)))
    case = "The validation case of the paper" if data.references_apply else (
        "A variant of the paper's validation case (" + data.differences_from_validation_case() + "; the experiment's "
        "and the paper's peaks are references for the validation case only and are not shown)")
    intro = Paragraph((
        f"{case}: a standing pedestrian, ", data.value("configuration.pedestrian.stature_m", 1.0, 2, "m"), ", ",
        data.value("configuration.pedestrian.mass_kg", 1.0, 1, "kg"), f", struck on the {data.struck_side} side by "
        f"{data.vehicle_description} at ", data.value("configuration.vehicle.speed_kmh", 1.0, 1, "km/h"), " braking at ",
        data.value("configuration.vehicle.deceleration_m_s2", 1.0, 2, "m/s²"), ". The measured signal is the resultant "
        "acceleration of the head centre of gravity, read as test data are (CFC 1000, SAE J211-1). Simulated ",
        data.value("configuration.solver.end_time_s", MS, 0, "ms"),
        " at most, until the body was at rest on the road" if data.has("trajectory_class") else "",
        " with ", str(data.get("configuration.solver.solver")).replace("_", " "), ", time step ",
        data.value("configuration.solver.time_step_s", MS, 3, "ms"), "."))
    fit = _fit_paragraph(data)
    blocks: list[Block] = [intro, *([fit] if fit else []),
                           Table("Result at a glance", ("quantity", "value"), tuple(rows)),
                           _figure(figures, "key_frames")]
    return Section("summary", "Summary", tuple(blocks), new_page=False)


def _segment_table(data: ReportData) -> Table:
    rows = []
    for segment in data.summary["segments"]:
        inertia = np.asarray(segment["inertia_kg_m2"]) * 1000.0
        cg = np.asarray(data.standing_cg_m[segment["name"]]) * MM
        rows.append((segment["name"].replace("_", " "), f"{segment['mass_kg']:.3f}",
                     *(f"{v:.1f}" for v in cg),
                     *(f"{inertia[i, j]:.2f}" for i, j in ((0, 0), (1, 1), (2, 2), (0, 1), (0, 2), (1, 2)))))
    total = sum(s["mass_kg"] for s in data.summary["segments"])
    rows.append(("total", f"{total:.3f}", "", "", "", "", "", "", "", "", ""))
    return Table("Segments", ("segment", "mass [kg]", "CG x [mm]", "CG y [mm]", "CG z [mm]", "Ixx", "Iyy", "Izz",
                              "Ixy", "Ixz", "Iyz"), tuple(rows),
                 note="CG: standing posture, feet on the floor, facing +x (x forward, y to the subject's left, z up). "
                      "Inertia about the CG in the segment frame, 10⁻³ kg m² (GEBOD principal moments rotated into "
                      "the segment frame).")


def _motion(name: str) -> str:
    return name.replace("_", " ")


def _joint_table(data: ReportData) -> Table:
    rows = []
    for joint in data.summary["joints"]:
        rows.append((joint["name"].replace("_", " "), joint["type"], joint["parent"].replace("_", " "),
                     joint["child"].replace("_", " "),
                     *(f"{v * MM:.1f}" for v in joint["parent_position_m"]),
                     *(f"{v * MM:.1f}" for v in joint["child_position_m"])))
    return Table("Joints", ("joint", "type", "parent", "child", "parent x", "parent y", "parent z",
                            "child x", "child y", "child z"), tuple(rows),
                 note="Joint centre in the parent's and in the child's segment frame, mm (GEBOD joint centres, scaled). "
                      "Revolute joints turn about the joint frame's y axis; the joint frame is the parent's frame in "
                      "the standing posture.")


def _limit_table(data: ReportData) -> Table:
    rows = []
    for joint in data.summary["joints"]:
        for number, (axis, (low, high)) in enumerate(joint["range_deg"].items()):
            lower_motion, upper_motion = joint["motions"][axis]
            rows.append((joint["name"].replace("_", " ") if number == 0 else "", axis, f"{low:.1f}",
                         _motion(lower_motion), f"{high:.1f}", _motion(upper_motion),
                         f"{joint['limit_stiffness_Nm_per_rad'][axis]:.0f}", f"{joint['transition_deg'][axis]:.1f}",
                         f"{joint['joint_damping_Nms_per_rad'][axis]:.3f}",
                         f"{joint['stop_damping_Nms_per_rad'][axis]:.1f}"))
    return Table("Ranges of motion and limit parameters", (
        "joint", "axis", "lower [deg]", "motion towards lower", "upper [deg]", "motion towards upper",
        "k [N m/rad]", "δ [deg]", "joint damping [N m s/rad]", "stop damping [N m s/rad]"), tuple(rows),
        wrap=(3, 5),
        note="Joint angle: rotation-vector component of the child frame relative to the parent frame, in the joint "
             "frame. Limit law per axis: T = −k (θ − θ_limit) STEP(θ, θ_limit, 0, θ_limit ± δ, 1) (ADAMS STEP); "
             "the joint damping acts everywhere, the stop damping is ramped in with the same STEP. Left-side limits "
             "are the mirror image of the right side's (x and z negated). Sources: appendix.")


def model_section(data: ReportData, figures: Mapping[str, Figure]) -> Section:
    """Subject, images of the model, segment table and joint table."""
    subject = data.summary["subject"]
    intro = Paragraph(f"{subject['name']}: {subject['mass_kg']:.2f} kg, stature {subject['stature_m']:.3f} m "
                      f"(floor to vertex of the standing model). Scale factors from the GEBOD 50th-percentile male: "
                      f"mass {subject['mass_factor']:.4f}, length {subject['length_factor']:.4f}, inertia mass × length². "
                      f"15 rigid segments and 14 joints (revolute knees and elbows, spherical elsewhere) with "
                      f"physiological joint limits. Segment frames: origin at the CG; standing: x forward, y to the "
                      f"subject's left, z up.")
    return Section("model", "The model", (intro, _figure(figures, "model"), _segment_table(data), _joint_table(data),
                                           _limit_table(data)))


def impact_section(data: ReportData, figures: Mapping[str, Figure]) -> Section:
    """Time histories of the impact."""
    first = Paragraph(("Every time is from time zero (T0), first vehicle contact as SAE J211 sets it for tests: the "
                       "first sample with a body-vehicle contact force of 50 N or more, ",
                       _ms(data, "time_zero.simulation_time_s", 1), " after the start of the simulation (which is at ",
                       _ms(data, "time_zero.simulation_start_time_s", 1), "). Head contact from ",
                       _ms(data, "head_first_contact_time_s", 1), ", peak head acceleration at ",
                       _ms(data, "head_acceleration_peak_cfc1000_time_s", 1), "."))
    names = ("animation", "head_acceleration", "head_contact_force", "trajectories", "joint_angles_neck_trunk",
             "joint_angles_limbs", "loads")
    return Section("impact", "The impact", (first, *(_figure(figures, name) for name in names)))


def event_section(data: ReportData, figures: Mapping[str, Figure]) -> Section | None:
    """A run to rest (``--to-rest``): the trajectory, the throw, the rest and the head's ground impact (None for
    a run that stops at the end time)."""
    if not data.has("trajectory_class"):
        return None
    rows: list[tuple[Text, ...]] = [
        ("trajectory class", str(data.get("trajectory_class")),
         "Ravani et al. (1981): forward projection when the front's leading edge is above the body's CG at first "
         "contact, wrap when below, fender or roof vault when the body comes to rest behind the front"),
        ("vehicle front's leading edge", data.value("vehicle_leading_edge_height_m", 1.0, 2, "m"),
         "the top of its steep part"),
        ("throw distance", data.value("throw_distance_m", 1.0, 2, "m"),
         "whole-body CG at first contact to its rest position, horizontal"),
        ("at rest", (data.value("rest_time_s", 1.0, 2, "s"), " after T0") if data.get("at_rest") else
         "not by the end of the run", str(data.get("rest_criterion")))]
    if data.get("at_rest") and data.has("rest_fastest_segment_speed_m_s"):
        rows.append(("fastest segment at rest", data.value("rest_fastest_segment_speed_m_s", 1.0, 2, "m/s"),
                     "a limb still settling when the body has stopped (rest measure "
                     f"{data.get('rest_measure')})"))
    if data.get("ground_impact_time_s") is not None:
        rows += [
            ("head ground impact", (_ms(data, "ground_impact_time_s"), " after T0, at ",
                                    data.value("ground_impact_head_speed_m_s", 1.0, 1, "m/s")),
             "the head's first road contact force of 10 N or more; head CG speed, global"),
            ("ground impact: head peak, CFC 1000", (_g(data, "ground_impact_head_acceleration_peak_cfc1000_g"),),
             "from 5 ms before the ground impact to the end (the vehicle-impact criteria are taken before it)"),
            ("ground impact: HIC15", (data.value("ground_impact_hic15", decimals=0),),
             "the road is rigid: the head's own curve is the only compliance")]
    else:
        rows.append(("head ground impact", "none", "the head never touched the road"))
    table = Table("The whole event to rest", ("quantity", "value", "how"), tuple(rows), wrap=(2,))
    return Section("event", "The whole event", (table, _figure(figures, "event")))


def _peak_table(data: ReportData) -> Table:
    references = ("experiment", "seed_simulation") if data.references_apply else ()

    def row(label: str, peak: str, time: str, prefix: str | None) -> tuple[Text, ...]:
        cells: list[Text] = [label, _g(data, peak), _ms(data, time)]
        for reference in references:
            if prefix is None:
                cells += ["", ""]
            else:
                cells += [_percent(data, f"peak_{prefix}_error_vs_{reference}_relative"),
                          _ms(data, f"peak_{prefix}_time_error_vs_{reference}_s", signed=True)]
        return tuple(cells)

    rows = [row("hbexu, CFC 1000 (the validation value)", "head_acceleration_peak_cfc1000_g",
                "head_acceleration_peak_cfc1000_time_s", "cfc1000"),
            row("hbexu, raw", "head_acceleration_peak_g", "head_acceleration_peak_time_s", "raw")]
    header = ("", "peak", "time from T0")
    note = "Times from T0 (first vehicle contact), to 0.1 ms, the sample interval of the channels."
    if references:
        rows += [row("experiment (Kovanda et al. 2005)", "reference_experiment_peak_g",
                     "reference_experiment_peak_time_from_t0_s", None),
                 row("the paper's ADAMS model", "reference_seed_simulation_peak_g",
                     "reference_seed_simulation_peak_time_from_t0_s", None)]
        header += ("peak vs experiment", "time vs experiment", "peak vs paper's model", "time vs paper's model")
        note += (" The references' times are shown from T0 (see below). Errors: peak relative to the reference, time "
                 "as the difference (hbexu minus reference) on the experiment's clock. Reference values as printed in "
                 "the paper, in g (see the unit plausibility below).")
    else:
        note += (" The experiment and the paper's model are references for the validation case only; this run "
                 f"differs: {data.differences_from_validation_case()}.")
    return Table("Peak of the resultant head CG acceleration", header, tuple(rows), wrap=(0,), note=note)


def _criteria_table(data: ReportData) -> Table:
    rows: list[tuple[Text, ...]] = [
        ("HIC15", (data.value("hic15", decimals=0),), ("window ", _ms(data, "hic15_t1_s"), " to ", _ms(data, "hic15_t2_s"))),
        ("HIC36", (data.value("hic36", decimals=0),), ("window ", _ms(data, "hic36_t1_s"), " to ", _ms(data, "hic36_t2_s"))),
        ("3 ms clip", _g(data, "head_3ms_clip_g"), str(data.get("head_3ms_clip_method"))),
        ("3 ms clip, continuous interval", _g(data, "head_3ms_clip_continuous_g"), "longest single interval of 3 ms"),
        ("first vehicle contact (T0)", _ms(data, "first_vehicle_contact_time_s"), "body-vehicle force 50 N or more"),
        ("head first contact", _ms(data, "head_first_contact_time_s"), "head-vehicle force 50 N or more"),
        ("head impact time", _ms(data, "head_impact_time_s"), "head first contact after the first vehicle contact"),
        ("head impact speed", data.value("head_impact_speed_m_s", 1.0, 2, "m/s"), "head CG relative to the vehicle, "
                                                                                   "just before head contact"),
        ("head contact force, peak", data.value("head_contact_force_peak_N", 1e-3, 2, "kN"), "resultant"),
        ("head deformation, peak", data.value("head_deformation_peak_m", MM, 2, "mm"),
         "the head's loading curve at the peak force"),
        ("vehicle deformation, peak", data.value("vehicle_deformation_peak_m", MM, 2, "mm"),
         f"the struck vehicle zone's loading curve at the peak force "
         f"({str(data.get('head_strike_region')).replace('_', ' ')})"),
    ]
    return Table("Head criteria and head impact", ("criterion", "value", "definition"), tuple(rows), wrap=(2,),
                 note="From the CFC 1000 resultant head CG acceleration (hbexu.analysis); times from T0. The other "
                      "criteria, with their risks: the next section.")


def _calibration_table(data: ReportData) -> Table:
    units = {"windscreen_frame_stiffness_N_per_m": (1e-6, 0, "kN/mm"), "initial_gap_m": (MM, 1, "mm")}
    rows = []
    for name, entry in data.get("calibrated_parameters").items():
        scale, decimals, unit = units.get(name, (1.0, None, ""))
        key = f"calibrated_parameters.{name}"
        inside = entry["low"] <= entry["value"] <= entry["high"]
        rows.append((name, data.value(f"{key}.value", scale, decimals, unit),
                     (data.value(f"{key}.low", scale, decimals), " to ", data.value(f"{key}.high", scale, decimals, unit)),
                     "yes" if inside else "NO", str(entry["why"])))
    return Table("Calibrated parameters", ("parameter", "value", "plausible range", "in range", "why this range"),
                 tuple(rows), wrap=(4,), note="Fitted by `hbexu calibrate pedestrian-van` to the experiment's peak "
                                              "(hbexu/data/pedestrian_van_calibration.toml).")


def _convergence_block(data: ReportData) -> Block:
    if not data.has("convergence.half_time_step_s"):
        reason = data.get("convergence.half_step_error") if data.has("convergence.half_step_error") else \
            "not run: simulate with --convergence"
        return Paragraph(f"Step-size convergence: {reason}.", "note")
    verdict = "yes" if data.get("convergence.converged_within_2_percent") else "NO"
    rows = (("time step", _ms(data, "convergence.time_step_s", 4), _ms(data, "convergence.half_time_step_s", 4), ""),
            ("peak, CFC 1000", _g(data, "convergence.peak_cfc1000_g.0"), _g(data, "convergence.peak_cfc1000_g.1"),
             _percent(data, "convergence.peak_change_relative")),
            ("time of the peak", _ms(data, "convergence.peak_cfc1000_time_s.0"),
             _ms(data, "convergence.peak_cfc1000_time_s.1"), _percent(data, "convergence.peak_time_change_relative")),
            ("both within 2 %", "", "", verdict))
    if data.has("convergence.event"):
        from hbexu.scenarios.impact import EVENT_CONVERGENCE_KEYS

        rows += tuple((label, _event_value(data, key, 0), _event_value(data, key, 1),
                       _percent(data, f"convergence.event_change_relative.{key}"))
                      for key, label in EVENT_CONVERGENCE_KEYS.items())
    return Table("Step-size convergence", ("", "h", "h / 2", "change"), rows,
                 note="The same run at half the time step; the change is relative to the run at h. A run to rest "
                      "also compares the whole event: after the vehicle the body tumbles for a second or more, and "
                      "where and how it lands need not converge as the vehicle impact does.")


def _event_value(data: ReportData, key: str, index: int) -> Text:
    path = f"convergence.event.{key}.{index}"
    if key.endswith("_g"):
        return _g(data, path)
    if key.endswith("_time_s"):
        return data.value(path, 1.0, 3, "s")
    return data.value(path, 1.0, 2 if key.endswith("_m") else 0, "m" if key.endswith("_m") else "")


def _plausibility_block(data: ReportData) -> list[Block]:
    if not data.has("unit_plausibility_deformation_estimate_m"):
        return [Paragraph("Unit plausibility: no head contact, no estimate.", "note")]
    estimate = "unit_plausibility_deformation_estimate_m"
    rows = (("head impact speed v", data.value("head_impact_speed_m_s", 1.0, 2, "m/s")),
            ("peak a (CFC 1000)", _g(data, "head_acceleration_peak_cfc1000_g")),
            ("deformation v² / a if the printed peak is in g", data.value(estimate, MM, 2, "mm")),
            ("deformation v² / a if it were in m/s²", data.value(estimate, MM * G_M_S2, 1, "mm")),
            ("hbexu head deformation (head curve at the peak force)", data.value("head_deformation_peak_m", MM, 2, "mm")),
            ("hbexu vehicle deformation (zone curve at the peak force)", data.value("vehicle_deformation_peak_m", MM, 2, "mm")))
    text = ("The paper prints its peaks in g. Stopping the head from the impact speed at the peak deceleration "
            "takes about v² / a of head and vehicle deformation (the order of magnitude; a constant deceleration "
            "would take half of it). A few millimetres fit a rigid head on a stiff structure such as the "
            "windscreen frame; about ten times more would fit a windscreen or sheet metal. The printed unit is "
            "kept as the reference.")
    return [Table("Unit plausibility", ("", "value"), rows), Paragraph(text, "note")]


def _time_origin_paragraph(data: ReportData) -> Paragraph:
    """Time zero, and how the experiment's clock relates to it."""
    text: list[Text] = ["Time origin. Every time here counts from time zero (T0), first vehicle contact as SAE J211 "
                        "sets it: the first sample with a body-vehicle force of 50 N or more, ",
                        _ms(data, "time_zero.simulation_time_s"), " after the start of the simulation. The "
                        "experiment does not say when its clock starts. The fitted gap encodes the assumption that it "
                        "starts when the vehicle is ", data.value("configuration.vehicle.initial_gap_m", MM, 1, "mm"),
                        " from the body, at the start of the simulation, ",
                        _ms(data, "experiment_time_origin_s", signed=True), " from T0 (experiment_time_origin_s)"]
    if data.references_apply:
        text += [": the printed reference times, ", _ms(data, "reference_experiment_peak_time_s"), " (experiment) and ",
                 _ms(data, "reference_seed_simulation_peak_time_s"), " (the paper's model), are ",
                 _ms(data, "reference_experiment_peak_time_from_t0_s"), " and ",
                 _ms(data, "reference_seed_simulation_peak_time_from_t0_s"), " from T0, and hbexu's peak at ",
                 _ms(data, "head_acceleration_peak_cfc1000_time_s"), " from T0 is ",
                 _ms(data, "head_acceleration_peak_cfc1000_time_on_experiment_clock_s"), " on the experiment's clock"]
    text += [". Times that need no such assumption count from T0: the head impact time (",
             _ms(data, "head_impact_time_s"), ")."]
    return Paragraph(tuple(text), "note")


def _literature_table(data: ReportData) -> list[Block]:
    if not data.has("literature_checks"):
        return [Paragraph("Checks against published figures: not run (simulate with --checks).", "note")]
    rows = []
    for i, row in enumerate(data.get("literature_checks.rows")):
        key = f"literature_checks.rows.{i}"
        if row["kind"] in ("decreasing", "increasing"):
            speeds = ", ".join(f"{v:g}" for v in row["speeds_kmh"])
            shown: Text = (f"{row['kind']} over {speeds} km/h: ",
                           *(part for j, _ in enumerate(row["hbexu"]) for part in
                             ((", " if j else ""), data.value(f"{key}.hbexu.{j}", decimals=3))))
            published: Text = str(row["published"])
            speed: Text = "-"
        else:
            shown = (data.value(f"{key}.hbexu", decimals=3),)
            published = (f"{row['low']:g} to {row['high']:g}" if row["low"] is not None else f"at most {row['high']:g}")
            speed = data.value(f"{key}.speed_kmh", decimals=0)
        rows.append((row["quantity"], speed, published, shown, "yes" if row["inside"] else "NO", row["status"],
                     row["source"] + (f" Note: {row['note']}" if row["note"] else "")))
    table = Table("Checks nobody fitted: published pedestrian-impact figures", (
        "quantity", "speed [km/h]", "published", "hbexu", "inside", "status", "source"), tuple(rows), wrap=(0, 5, 6),
        note="With the calibrated values frozen; every figure from hbexu/data/pedestrian_kinematics_literature.toml "
             "with its citation. Status: whether its number was read in the source, derived from mechanics or "
             "given from memory of the source (to be checked before it is used as a target).")
    return [table]


def _sensitivity_table(data: ReportData) -> list[Block]:
    if not data.has("sensitivity"):
        return []
    rows = []
    for name, entry in data.get("sensitivity").items():
        key = f"sensitivity.{name}"
        rows.append((parameter_label(name), data.value(f"{key}.value", decimals=None),
                     data.value(f"{key}.step", decimals=None), "central" if entry["central"] else "one-sided",
                     data.value(f"{key}.peak_g_per_unit", decimals=None),
                     data.value(f"{key}.peak_time_s_per_unit", decimals=None),
                     data.value(f"{key}.peak_elasticity", decimals=3) if entry["peak_elasticity"] is not None else ""))
    return [Table("How sharp the fit is: sensitivity at the calibrated point", (
        "parameter", "value", "step", "difference", "d peak / d p [g per unit]", "d time / d p [s per unit]",
        "elasticity of the peak"), tuple(rows), wrap=(0,),
        note="Finite differences of the CFC 1000 head peak and its time (SI units of the parameter); one-sided at "
             "the end of a range. Elasticity: relative change of the peak per relative change of the parameter.")]


def validation_section(data: ReportData, figures: Mapping[str, Figure]) -> Section:
    """Peak against the experiment and the paper's model, the checks nobody fitted, criteria, calibration and its
    sensitivity, convergence, plausibility."""
    return Section("validation", "Validation", (_peak_table(data), _time_origin_paragraph(data),
                                                *_literature_table(data), _criteria_table(data),
                                                _convergence_block(data), *_plausibility_block(data),
                                                _calibration_table(data), *_sensitivity_table(data)))


def _config_tables(data: ReportData) -> list[Table]:
    """The configuration, one short table per section (so that a page break moves a whole table)."""
    tables = []
    for group, entries in data.get("configuration").items():
        rows = []
        for name, value in entries.items():
            key = f"configuration.{group}.{name}"
            shown: Text = data.value(key, decimals=None) if isinstance(value, (int, float)) and \
                not isinstance(value, bool) else str(value)
            rows.append((name, shown))
        tables.append(Table(f"Configuration: {group}", ("parameter", "value"), tuple(rows)))
    return tables


def run_section(data: ReportData, figures: Mapping[str, Figure]) -> Section:
    """Run metadata: performance, configuration and library versions."""
    performance = Table("Run", ("", "value"), (
        ("status", str(data.get("status"))),
        ("steps", data.value("steps", decimals=0)),
        ("wall time of the solve", data.value("wall_time_s", 1.0, 3, "s")),
        ("steps per second", data.value("steps_per_second", decimals=0)),
        ("real-time factor (simulated time / wall time)", data.value("real_time_factor", 1.0, 2)),
        ("result directory", str(data.result_dir))))
    versions = Table("Versions", ("library", "version"),
                     tuple((name, str(version)) for name, version in data.get("versions").items()))
    note = Paragraph("The configuration as written to results.json; SI units unless the name says otherwise.", "note")
    return Section("run", "Run", (performance, versions, note, *_config_tables(data)))


def _provenance_markdown(text: str) -> list[Block]:
    """PROVENANCE.md as blocks: its table, its sub-headings and paragraphs (markdown markup removed)."""
    blocks: list[Block] = []
    table: list[list[str]] = []
    paragraph: list[str] = []

    def clean(value: str) -> str:
        return re.sub(r"`([^`]*)`", r"\1", value).strip()

    def flush() -> None:
        if table:
            blocks.append(Table("Data sets", tuple(table[0]), tuple(tuple(r) for r in table[1:]), wrap=(1, 2)))
            table.clear()
        if paragraph:
            blocks.append(Paragraph(clean(" ".join(paragraph))))
            paragraph.clear()

    for line in text.splitlines():
        stripped = line.strip()
        if stripped.startswith("|"):
            cells = [clean(c) for c in stripped.strip("|").split("|")]
            if not all(set(c) <= set("-: ") for c in cells):
                table.append(cells)
        elif stripped.startswith("## "):
            flush()
            blocks.append(Paragraph(clean(stripped[3:]), "heading"))
        elif stripped.startswith("# ") or not stripped:
            flush()
        else:
            paragraph.append(stripped)
    flush()
    return blocks


def _rom_sources(data: ReportData) -> Table:
    rows, seen = [], set()
    for joint in data.subject.joints.values():
        base = joint.name.removeprefix("left_").removeprefix("right_")
        for limit in joint.limits:
            if (base, limit.axis) not in seen:
                seen.add((base, limit.axis))
                rows.append((base.replace("_", " "), limit.axis, limit.source))
    return Table("Sources of the ranges of motion (joint_limits.csv)", ("joint", "axis", "source"), tuple(rows),
                 wrap=(2,))


def provenance_section(data: ReportData, figures: Mapping[str, Figure]) -> Section:
    """Where every data set comes from: PROVENANCE.md, the range-of-motion sources, and each file's header."""
    from hbexu.data import data_text

    blocks: list[Block] = _provenance_markdown(data_text("PROVENANCE.md"))
    blocks.append(_rom_sources(data))
    blocks.append(Paragraph("The header of each data file (hbexu/data)", "heading"))
    for name in DATA_FILES:
        header = [line[1:].rstrip() for line in data_text(name).splitlines() if line.startswith("#")]
        blocks.append(Paragraph(name, "heading"))  # a heading stays with its code block across a page break
        blocks.append(Paragraph("\n".join(header), "code"))
    return Section("provenance", "Appendix: provenance of the data", tuple(blocks))


SectionFunction = Callable[[ReportData, Mapping[str, Figure]], "Section | None"]
SECTIONS: tuple[SectionFunction, ...] = (summary_section, model_section, impact_section, event_section,
                                         validation_section, injury_section, run_section, provenance_section)


def build_sections(data: ReportData, figures: Sequence[Figure],
                   sections: Sequence[SectionFunction] = SECTIONS) -> tuple[Section, ...]:
    """The report's sections in reading order; ``figures`` are every figure the sections place, by name."""
    by_name: dict[str, Any] = {figure.name: figure for figure in figures}
    built = (section(data, by_name) for section in sections)
    return tuple(section for section in built if section is not None)  # a section that does not apply is None

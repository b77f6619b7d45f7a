"""The report's injury-criteria section: every criterion of :mod:`hbexu.scenarios.injury` with its risk or the
tolerance it is read against, and where the constants come from (``injury_criteria.toml``)."""

from __future__ import annotations

from typing import Mapping

from hbexu.report.blocks import Block, Figure, Paragraph, Section, Table, Text
from hbexu.report.data import ReportData

PERCENT = 100.0


def _risk(data: ReportData, key: str, label: str) -> tuple[Text, ...]:
    return (label, " ", data.value(key, PERCENT, 1, "%"))


def _join(*parts: tuple[Text, ...]) -> tuple[Text, ...]:
    joined: list = []
    for number, part in enumerate(parts):
        joined += ([", "] if number else []) + list(part)
    return tuple(joined)


def _rows(data: ReportData) -> list[tuple[Text, ...]]:
    criteria = "injury_criteria"
    nij = f"{criteria}.nij"
    rows: list[tuple[Text, ...]] = [
        ("HIC15", (data.value("hic15", decimals=0),),
         _join(_risk(data, "hic15_ais2plus_risk", "AIS2+"), _risk(data, "hic15_ais3plus_risk", "AIS3+")),
         "NHTSA lognormal curves; pedestrian headform limit 1000 (GTR 9)"),
        ("HIC36", (data.value("hic36", decimals=0),),
         _join(_risk(data, "hic36_ais2plus_risk_prasad_mertz", "AIS2+"),
               _risk(data, "hic36_ais3plus_risk_prasad_mertz", "AIS3+"),
               _risk(data, "hic36_ais4plus_risk_prasad_mertz", "AIS4+")),
         "Prasad & Mertz (1985) curves (AIS4+ coefficients not verified)"),
        ("Nij", (data.value("nij_max", decimals=2), f" ({str(data.get('nij_max_load_case')).replace('_', '-')})"),
         _join(_risk(data, "nij_ais2plus_risk", "AIS2+"), _risk(data, "nij_ais3plus_risk", "AIS3+")),
         ("FMVSS 208 Hybrid III 50th-male intercepts scaled by λ = ", data.value(f"{nij}.length_ratio", decimals=4),
          " (Mertz et al. 2003): ", data.value(f"{nij}.intercepts.tension_N", 1e-3, 2, "kN"), " tension, ",
          data.value(f"{nij}.intercepts.compression_N", 1e-3, 2, "kN"), " compression, ",
          data.value(f"{nij}.intercepts.flexion_Nm", 1.0, 0, "N m"), " flexion, ",
          data.value(f"{nij}.intercepts.extension_Nm", 1.0, 0, "N m"), " extension; CFC 600")),
        ("upper neck tension / compression", (data.value("upper_neck_tension_peak_N", 1e-3, 2, "kN"), " / ",
                                              data.value("upper_neck_compression_peak_N", 1e-3, 2, "kN")),
         ("FMVSS 208 Hybrid III 50th male: ", data.value(f"{nij}.peak_limits_hybrid3_50th_male_N.tension", 1e-3, 2, "kN"),
          " / ", data.value(f"{nij}.peak_limits_hybrid3_50th_male_N.compression", 1e-3, 2, "kN")),
         "peaks at CFC 1000; dummy limits, for orientation"),
        ("BrIC", (data.value("bric", decimals=2),),
         _join(_risk(data, "bric_ais2plus_risk", "AIS2+"), _risk(data, "bric_ais3plus_risk", "AIS3+"),
               _risk(data, "bric_ais4plus_risk", "AIS4+")),
         ("Takhounts et al. (2013): peaks ", data.value("bric_wx_peak_rad_s", 1.0, 1), ", ",
          data.value("bric_wy_peak_rad_s", 1.0, 1), ", ", data.value("bric_wz_peak_rad_s", 1.0, 1, "rad/s"),
          " about the head's J211 x, y, z (CFC 60); MPS-based risk")),
    ]
    for side in ("right", "left"):
        struck = " (struck side)" if side == data.struck_side else ""
        rows.append((f"{side} knee lateral bending moment{struck}",
                     (data.value(f"{side}_knee_bending_moment_peak_Nm", 1.0, 0, "N m"),),
                     ("human tolerance ", data.value(f"{criteria}.knee.tolerance_Nm", 1.0, 0, "N m"), " (literature ",
                      data.value(f"{criteria}.knee.tolerance_literature_Nm.0", 1.0, 0), "-",
                      data.value(f"{criteria}.knee.tolerance_literature_Nm.1", 1.0, 0, "N m"), ")"),
                     "Kerrigan et al. (2003), PMHS knees; |Mx| of the lower-leg J211 frame, CFC 600"))
        rows.append((f"{side} knee lateral shear{struck}",
                     (data.value(f"{side}_knee_shear_force_peak_N", 1e-3, 2, "kN"),),
                     ("Kajzer et al.: ", data.value(f"{criteria}.knee.shear_tolerance_kN.0", 1.0, 1), "-",
                      data.value(f"{criteria}.knee.shear_tolerance_kN.1", 1.0, 1, "kN"), " (not verified)"),
                     "|Fy| of the lower-leg J211 frame, CFC 600"))
    rows += [
        ("lumbar axial force / shear / moment", (data.value("lumbar_axial_force_peak_N", 1e-3, 2, "kN"), " / ",
                                                 data.value("lumbar_shear_force_peak_N", 1e-3, 2, "kN"), " / ",
                                                 data.value("lumbar_moment_peak_Nm", 1.0, 0, "N m")),
         "no criterion applied", "peaks at CFC 600, abdomen J211 frame"),
        ("head wrap-around distance (WAD)", (data.value("head_strike_wrap_around_distance_m", 1.0, 2, "m"),),
         ("head strike at ", data.value("head_strike_height_m", 1.0, 2, "m"), " height, ",
          str(data.get("head_strike_region")).replace("_", " ")),
         "along the vehicle's contour from the ground (GTR 9), at the head's peak contact force"),
    ]
    return rows


def injury_section(data: ReportData, figures: Mapping[str, Figure]) -> Section:
    """The injury criteria with their risks or tolerances and sources."""
    intro = Paragraph("The criteria engineers read after a pedestrian impact, from the model's channels in SAE J211 "
                      "frames and signs. The model's joints do not fail and its soft tissues are contact curves, so a "
                      "value beyond a human tolerance says that a real body would be injured there, not what the model "
                      "would then do. Most risk curves were derived for dummies (Hybrid III, THOR); applied to a human "
                      "body model they are an approximation. Each constant, its source and whether its number was "
                      "checked: hbexu/data/injury_criteria.toml.")
    blocks: list[Block] = [intro, Table("Injury criteria", ("criterion", "value", "risk or reference", "method"),
                                        tuple(_rows(data)), wrap=(2, 3),
                                        note="Risks are probabilities of an injury of the AIS level or above.")]
    return Section("injury", "Injury criteria", tuple(blocks))

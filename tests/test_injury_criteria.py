"""Nij, BrIC and the injury-risk curves against hand calculations and published values."""

from __future__ import annotations

import math

import numpy as np
import pytest

from hbexu import HbexuInputError
from hbexu.analysis import Channel, ais3_probability_from_hic15
from hbexu.analysis.bric import bric, bric_critical_values
from hbexu.analysis.injury_data import criteria_entry, risk_curve
from hbexu.analysis.nij import NijIntercepts, nij, nij_intercepts

TIME = np.arange(6) * 1e-4


def _pair(fz, my):
    return Channel("Fz", "N", TIME, np.asarray(fz, dtype=float)), Channel("My", "N m", TIME, np.asarray(my, dtype=float))


def test_nij_picks_the_load_case_of_each_sample_hand_calculation():
    """50th-male intercepts 6806 / 6160 N, 310 / 135 N m: half the tension intercept with half the flexion
    intercept is Ntf = 1; each sample counts only for its own load case."""
    fz, my = _pair([3403.0, 3403.0, -3080.0, -1540.0, 0.0, 1000.0], [155.0, -33.75, -67.5, 77.5, 0.0, 0.0])
    result = nij(fz, my, nij_intercepts())
    assert result.tension_flexion == pytest.approx(1.0)
    assert result.tension_extension == pytest.approx(0.5 + 0.25)
    assert result.compression_extension == pytest.approx(1.0)
    assert result.compression_flexion == pytest.approx(0.25 + 0.25)
    assert result.maximum == pytest.approx(1.0) and result.load_case == "tension_flexion" and result.time_s == 0.0


def test_mertz_scaling_of_the_50th_male_gives_the_published_5th_female_intercepts():
    """Forces by lambda^2, moments by lambda^3 (Mertz et al. 2003): one lambda turns the FMVSS 208 Hybrid III
    50th-male intercepts into the 5th-female ones (4287 / 3880 N, 155 / 67 N m) within their rounding."""
    female = criteria_entry("nij.intercepts.hybrid3_5th_female_in_position")
    scale = math.sqrt(female["tension_N"] / 6806.0)
    scaled = nij_intercepts(length_ratio=scale)
    assert scaled.tension_N == pytest.approx(4287.0, abs=0.5)
    assert scaled.compression_N == pytest.approx(3880.0, abs=1.0)
    assert scaled.flexion_Nm == pytest.approx(155.0, abs=0.5)
    assert scaled.extension_Nm == pytest.approx(67.0, abs=0.6)
    assert nij_intercepts().document() == {"tension_N": 6806.0, "compression_N": 6160.0, "flexion_Nm": 310.0,
                                           "extension_Nm": 135.0}


@pytest.mark.parametrize("make, message", [
    (lambda: nij(Channel("Fz", "kN", TIME, np.zeros(6)), _pair(np.zeros(6), np.zeros(6))[1], nij_intercepts()),
     "Nij needs a scalar channel in N"),
    (lambda: nij(_pair(np.zeros(6), np.zeros(6))[0], Channel("My", "N m", TIME + 1.0, np.zeros(6)), nij_intercepts()),
     "one time axis"),
    (lambda: NijIntercepts(6806.0, -1.0, 310.0, 135.0), "compression_N must be > 0 N"),
    (lambda: nij_intercepts(length_ratio=0.0), "length_ratio must be > 0"),
    (lambda: nij_intercepts("hybrid3_99th_male"), "no entry 'nij.intercepts.hybrid3_99th_male'"),
])
def test_nij_errors_name_the_bad_value(make, message):
    with pytest.raises(HbexuInputError, match=message):
        make()


def test_bric_hand_calculation():
    """BrIC = sqrt(sum (w_max / w_crit)^2), peak magnitudes whatever their sign: the critical value about one axis
    alone is 1; half of each is sqrt(3) / 2."""
    critical = bric_critical_values()
    assert critical == (66.25, 56.45, 42.87)
    alone = Channel("w", "rad/s", TIME, np.column_stack([[0, -66.25, 10, 0, 0, 0], np.zeros(6), np.zeros(6)]))
    assert bric(alone).value == pytest.approx(1.0)
    half = Channel("w", "rad/s", TIME, np.tile(np.array(critical) * [0.5, -0.5, 0.5], (6, 1)))
    result = bric(half)
    assert result.value == pytest.approx(math.sqrt(3) / 2)
    assert result.peaks_rad_s == pytest.approx(np.array(critical) / 2)
    with pytest.raises(HbexuInputError, match="three head angular velocity components in rad/s"):
        bric(Channel("w", "deg/s", TIME, np.zeros((6, 3))))
    with pytest.raises(HbexuInputError, match="critical angular velocities must be three values > 0"):
        bric(half, (66.0, 0.0, 40.0))


def test_the_risk_curves_at_their_hand_computed_points():
    """Lognormal: 50 % at ln x = mu; logistic: 50 % at x = a / b; Weibull: 1 - 1/e at one scale past the location,
    0 at or below it."""
    ais3 = risk_curve("hic.risk.ais3plus_lognormal")
    assert ais3.probability(math.exp(7.45231)) == pytest.approx(0.5)
    assert ais3.probability(0.0) == 0.0
    assert ais3_probability_from_hic15(1000.0) == ais3.probability(1000.0) == pytest.approx(
        0.5 * math.erfc(-((math.log(1000.0) - 7.45231) / 0.73998) / math.sqrt(2)))
    assert risk_curve("nij.risk.ais3plus").probability(3.227 / 1.969) == pytest.approx(0.5)
    mps = risk_curve("bric.risk.mps_based", "ais3plus")
    assert mps.probability(0.987) == pytest.approx(1 - math.exp(-1))
    csdm = risk_curve("bric.risk.csdm_based", "ais4plus")
    assert csdm.probability(0.523) == 0.0 and csdm.probability(0.523 + 0.647) == pytest.approx(1 - math.exp(-1))
    assert mps.verified and mps.document()["parameters"] == {"location": 0.0, "shape": 2.84, "scale": 0.987}


def test_prasad_mertz_curves_against_the_published_risks_at_hic_1000():
    """'At a HIC of 1000, there is an 18 % probability of a severe (AIS4+), 55 % of a serious (AIS3+) and 90 % of
    a moderate (AIS2+) head injury' (Wikipedia, Head injury criterion): the curves give 16.9, 53.2 and 89.5 %."""
    for level, published in (("ais4plus", 0.18), ("ais3plus", 0.55), ("ais2plus", 0.90)):
        assert risk_curve("hic.risk.prasad_mertz", level).probability(1000.0) == pytest.approx(published, abs=0.02)


@pytest.mark.parametrize("path, level, message", [
    ("hic.risk.prasad_mertz", None, "level must be one of"),
    ("bric.risk.mps_based", "ais7plus", "level must be one of \\['ais1plus'"),
    ("hic.limits", None, "not a risk curve"),
    ("hic.risk.nothing", None, "no entry 'hic.risk.nothing'"),
])
def test_risk_curve_errors_name_the_bad_value(path, level, message):
    with pytest.raises(HbexuInputError, match=message):
        risk_curve(path, level)
    if level is None and path == "hic.limits":
        with pytest.raises(HbexuInputError, match="must be >= 0"):
            risk_curve("hic.risk.ais2plus_lognormal").probability(-1.0)


def test_the_knee_tolerance_and_what_hbexu_uses_are_sourced():
    knee = criteria_entry("leg.human.knee_kerrigan_2003")
    assert knee["knee_lateral_bending_moment_Nm"] == 134.0 and knee["verified"]
    for name in ("nij", "bric", "hic", "knee", "wad"):
        assert criteria_entry(f"use.{name}")

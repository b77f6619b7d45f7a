"""Engineering analysis of simulation output, as crash and pedestrian-safety engineers read it.

- :mod:`~hbexu.analysis.signals`: :class:`Channel`, a named, validated time series.
- :mod:`~hbexu.analysis.filters`: CFC filter of SAE J211-1 / ISO 6487.
- :mod:`~hbexu.analysis.criteria`: peak, HIC15 / HIC36, 3 ms clip, AIS3+ risk.
- :mod:`~hbexu.analysis.nij`, :mod:`~hbexu.analysis.bric`: Nij (with Mertz-scaled intercepts) and BrIC;
  :mod:`~hbexu.analysis.injury_data`: the criteria's constants and risk curves (``injury_criteria.toml``).
- :mod:`~hbexu.analysis.j211`: SAE J211 segment frames, accelerometer readings, load-cell signs.
- :mod:`~hbexu.analysis.rating`: ISO/TS 18571 objective rating against a test curve.
- :mod:`~hbexu.analysis.isomme`: ISO-MME (ISO/TS 13499) export and import.

Typical head-impact chain: ``cfc_filter(head_acc_xyz, 1000).resultant()``, then
``hic15(...)`` and ``ais3_probability_from_hic15(...)``. All functions are pure:
they return new values and never change their inputs.
"""

from hbexu.analysis.bric import BricResult, bric, bric_critical_values
from hbexu.analysis.criteria import (HIC15_WINDOW_S, HIC36_WINDOW_S, STANDARD_GRAVITY_M_PER_S2, ClipResult, HicResult,
                                     Peak, ais3_probability_from_hic15, clip_3ms, exceedance_level, hic, hic15, hic36,
                                     peak)
from hbexu.analysis.filters import (ISO_6487_K, SAE_J211_K, STANDARD_CFC_CLASSES, CfcCoefficients, SamplingRateWarning,
                                    cfc_coefficients, cfc_filter, cfc_filter_values, cfc_startup_padlen)
from hbexu.analysis.injury_data import RiskCurve, criteria_entry, risk_curve
from hbexu.analysis.isomme import (FILTER_CLASS_LETTERS, HUMAN_MODEL_CODES, ChannelCode, IsoMmeChannel, IsoMmeLimits,
                                   IsoMmeTest, build_channel_code, filter_class_letter, read_isomme, write_isomme)
from hbexu.analysis.j211 import SEGMENT_TO_J211, accelerometer_j211, local_to_j211, to_j211
from hbexu.analysis.nij import NijIntercepts, NijResult, nij, nij_intercepts
from hbexu.analysis.rating import (Iso18571Parameters, Iso18571Rating, dtw_warping_path, iso18571_grade,
                                   iso18571_rating, iso18571_rating_values)
from hbexu.analysis.signals import Channel, resample_uniform, uniform_sample_interval_s

__all__ = [
    "FILTER_CLASS_LETTERS", "HIC15_WINDOW_S", "HIC36_WINDOW_S", "HUMAN_MODEL_CODES", "ISO_6487_K", "SAE_J211_K",
    "SEGMENT_TO_J211", "STANDARD_CFC_CLASSES", "STANDARD_GRAVITY_M_PER_S2",
    "BricResult", "CfcCoefficients", "Channel", "ChannelCode", "ClipResult", "HicResult", "Iso18571Parameters",
    "Iso18571Rating", "IsoMmeChannel", "IsoMmeLimits", "IsoMmeTest", "NijIntercepts", "NijResult", "Peak",
    "RiskCurve", "SamplingRateWarning",
    "accelerometer_j211", "ais3_probability_from_hic15", "bric", "bric_critical_values", "build_channel_code",
    "cfc_coefficients", "cfc_filter", "cfc_filter_values", "cfc_startup_padlen", "clip_3ms", "criteria_entry",
    "dtw_warping_path", "exceedance_level", "filter_class_letter", "hic", "hic15", "hic36", "iso18571_grade",
    "iso18571_rating", "iso18571_rating_values", "local_to_j211", "nij", "nij_intercepts", "peak", "read_isomme",
    "resample_uniform", "risk_curve", "to_j211", "uniform_sample_interval_s", "write_isomme",
]

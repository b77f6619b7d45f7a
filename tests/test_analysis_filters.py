"""CFC filter (SAE J211-1 Appendix C / ISO 6487): coefficients, start-up, response."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import signal

from hbexu.analysis import (
    ISO_6487_K,
    SAE_J211_K,
    STANDARD_CFC_CLASSES,
    Channel,
    SamplingRateWarning,
    cfc_coefficients,
    cfc_filter,
    cfc_filter_values,
    cfc_startup_padlen,
)

# Test vectors of the reference (shared/reference/crash_analysis_conventions.md, section 1):
# k = 2.0775, T = 1e-4 s.
REFERENCE_COEFFICIENTS = {
    1000: (0.2192314172, 0.3118965450, -0.1888222139),
    180: (0.0117962711, 1.6701174633, -0.7173025477),
    60: (0.0014523675, 1.8893432242, -0.8951526941),
}


@pytest.mark.parametrize("cfc", sorted(REFERENCE_COEFFICIENTS))
def test_coefficients_match_reference_table(cfc):
    a0, b1, b2 = REFERENCE_COEFFICIENTS[cfc]
    c = cfc_coefficients(cfc, 1e-4, k=2.0775)
    assert c.a0 == pytest.approx(a0, abs=1e-9)
    assert c.b1 == pytest.approx(b1, abs=1e-9)
    assert c.b2 == pytest.approx(b2, abs=1e-9)
    assert c.a1 == 2.0 * c.a0
    assert c.a2 == c.a0


@pytest.mark.parametrize("cfc", STANDARD_CFC_CLASSES)
@pytest.mark.parametrize("interval_s", [1e-4, 5e-5, 1e-5])
def test_coefficients_are_a_prewarped_2_pole_butterworth(cfc, interval_s):
    c = cfc_coefficients(cfc, interval_s)
    b_ref, a_ref = signal.butter(2, SAE_J211_K * cfc, fs=1.0 / interval_s)
    b, a = c.as_transfer_function()
    np.testing.assert_allclose(b, b_ref, rtol=1e-10, atol=1e-15)
    np.testing.assert_allclose(a, a_ref, rtol=1e-10, atol=1e-15)
    # Unit DC gain of one pass: (a0 + a1 + a2) / (1 - b1 - b2) = 1.
    assert (c.a0 + c.a1 + c.a2) / (1.0 - c.b1 - c.b2) == pytest.approx(1.0, rel=1e-12)


def test_iso_6487_factor():
    assert ISO_6487_K == pytest.approx(2.0833, abs=5e-5)
    assert ISO_6487_K == pytest.approx(1.25 * 5.0 / 3.0, rel=1e-15)
    assert cfc_coefficients(1000, 1e-4, k=ISO_6487_K).a0 > cfc_coefficients(1000, 1e-4).a0


def test_startup_padlen_is_10_ms_but_at_least_100_samples():
    assert cfc_startup_padlen(1e-4) == 100
    assert cfc_startup_padlen(1e-5) == 1000
    assert cfc_startup_padlen(2e-5) == 500
    assert cfc_startup_padlen(1e-3) == 100


@pytest.mark.parametrize("cfc", STANDARD_CFC_CLASSES)
@pytest.mark.parametrize("interval_s", [1e-4, 2.5e-5])
def test_filter_equals_filtfilt_with_odd_padding(cfc, interval_s):
    rng = np.random.default_rng(cfc)
    x = rng.standard_normal((4000, 3)).cumsum(axis=0) + 5.0 * rng.standard_normal((4000, 3))
    b, a = signal.butter(2, SAE_J211_K * cfc, fs=1.0 / interval_s)
    padlen = max(100, round(0.01 / interval_s))
    expected = signal.filtfilt(b, a, x, axis=0, padtype="odd", padlen=padlen)
    got = cfc_filter_values(x, interval_s, cfc)
    np.testing.assert_allclose(got, expected, rtol=0, atol=1e-9 * np.max(np.abs(x)))
    # The default scipy padlen (9 samples) is a different start-up: the ends differ.
    default = signal.filtfilt(b, a, x, axis=0)
    assert np.max(np.abs(default[:20] - got[:20])) > 1e-6


@pytest.mark.parametrize("cfc", STANDARD_CFC_CLASSES)
@pytest.mark.parametrize("interval_s", [1e-4, 1e-5])
def test_the_blocked_section_equals_lfilter(cfc, interval_s):
    """The 2-pole section in numpy (blocks and a scan over them) against scipy.signal.lfilter with the same
    initial state, for records shorter than, equal to, one more than and many times a block. At J211's 10 kHz
    it agrees to 1e-13 of the signal; 10 x oversampled (CFC 60 at 100 kHz: poles within 0.6 % of 1) to 1e-11
    (lfilter's own rounding there is 2e-13 against long-double arithmetic, the blocked section's 2e-12)."""
    from hbexu.analysis.filters import _BLOCK_SAMPLES, _second_order_section, _steady_state

    b, a = cfc_coefficients(cfc, interval_s).as_transfer_function()
    np.testing.assert_allclose(_steady_state(b, a), signal.lfilter_zi(b, a), rtol=1e-13)
    rng = np.random.default_rng(cfc)
    tolerance = 1e-13 if interval_s == 1e-4 else 1e-11
    for length in (1, 2, _BLOCK_SAMPLES - 1, _BLOCK_SAMPLES, _BLOCK_SAMPLES + 1, 1000, 33301):
        x = 100.0 * rng.standard_normal(length).cumsum() + 50.0
        state = signal.lfilter_zi(b, a) * x[0] + rng.standard_normal(2)
        expected = signal.lfilter(b, a, x, zi=state)[0]
        np.testing.assert_allclose(_second_order_section(b, a, x, state), expected, rtol=0,
                                   atol=tolerance * np.abs(x).max(), err_msg=f"{length} samples")


def test_short_record_reflects_all_it_has():
    x = np.random.default_rng(1).standard_normal(50)
    b, a = signal.butter(2, SAE_J211_K * 180, fs=1e4)
    expected = signal.filtfilt(b, a, x, padtype="odd", padlen=49)
    np.testing.assert_allclose(cfc_filter_values(x, 1e-4, 180), expected, atol=1e-12)


@pytest.mark.parametrize("cfc", STANDARD_CFC_CLASSES)
def test_constant_passes_unchanged_and_linear_trend_has_no_lag(cfc):
    interval_s = 1e-4
    t = np.arange(3000) * interval_s
    np.testing.assert_allclose(cfc_filter_values(np.full(t.size, 7.5), interval_s, cfc), 7.5, rtol=1e-12)
    ramp = 3.0 + 50.0 * t
    out = cfc_filter_values(ramp, interval_s, cfc)
    # A phaseless filter with unit DC gain does not delay a ramp; point reflection keeps
    # the ends on it up to a small start-up transient.
    interior = slice(300, -300)
    np.testing.assert_allclose(out[interior], ramp[interior], rtol=1e-9)
    np.testing.assert_allclose(out, ramp, atol=1e-4 * np.ptp(ramp))


def _steady_gain(cfc: float, frequency_hz: float, interval_s: float = 1e-4) -> tuple[float, float]:
    """Amplitude ratio and phase (rad) of a filtered steady sine, fitted in the middle."""
    t = np.arange(round(1.0 / interval_s)) * interval_s
    out = cfc_filter_values(np.sin(2 * np.pi * frequency_hz * t), interval_s, cfc)
    middle = slice(t.size // 5, 4 * t.size // 5)
    angle = 2 * np.pi * frequency_hz * t[middle]
    basis = np.column_stack([np.sin(angle), np.cos(angle)])
    (s, c), *_ = np.linalg.lstsq(basis, out[middle], rcond=None)
    return math.hypot(s, c), math.atan2(c, s)


@pytest.mark.parametrize("cfc", STANDARD_CFC_CLASSES)
@pytest.mark.parametrize("ratio", [0.1, 1.0, 5.0 / 3.0, 3.0])
def test_steady_sine_gain_is_the_squared_butterworth_response(cfc, ratio):
    interval_s = 1e-4
    frequency_hz = ratio * cfc
    gain, phase = _steady_gain(cfc, frequency_hz, interval_s)
    # Forward-backward: |H|^2 of the bilinear 2-pole Butterworth, no phase.
    warped = math.tan(math.pi * frequency_hz * interval_s) / math.tan(math.pi * SAE_J211_K * cfc * interval_s)
    assert gain == pytest.approx(1.0 / (1.0 + warped**4), rel=1e-6)
    assert abs(phase) < 1e-6


@pytest.mark.parametrize("cfc", STANDARD_CFC_CLASSES)
def test_response_meets_j211_pass_band(cfc):
    # J211-1: within +0.5 / -1 dB from 0.1 Hz up to F_H = CFC.
    for frequency_hz in (0.1 * cfc, 0.5 * cfc, cfc):
        gain_db = 20 * math.log10(_steady_gain(cfc, frequency_hz)[0])
        assert -1.0 <= gain_db <= 0.5


def test_minus_3_db_at_five_thirds_cfc_when_sampling_is_fine():
    # k = 2.0775 puts the -3 dB point of the 4-pole phaseless filter at F_N = 5/3 CFC
    # (analog limit: ((5/3) / 2.0775)^4 = sqrt(2) - 1). CFC 60 at 10 kHz is near that limit.
    gain, _ = _steady_gain(60, 100.0)
    assert 20 * math.log10(gain) == pytest.approx(-3.0, abs=0.05)


def test_channel_filter_is_componentwise_and_pure():
    t = np.arange(2000) * 1e-4
    rng = np.random.default_rng(7)
    values = rng.standard_normal((t.size, 3))
    channel = Channel("head_acc", "g", t, values)
    filtered = cfc_filter(channel, 1000)
    for axis in range(3):
        np.testing.assert_array_equal(filtered.values[:, axis], cfc_filter_values(values[:, axis], 1e-4, 1000))
    assert filtered.name == channel.name and filtered.unit == "g"
    np.testing.assert_array_equal(channel.values, values)  # input untouched
    # Filtering the resultant is not the same as the resultant of filtered components.
    assert not np.allclose(filtered.resultant().values, cfc_filter(channel.resultant(), 1000).values)


def test_non_uniform_sampling_is_rejected():
    t = np.arange(500) * 1e-4
    t[250:] += 3e-5
    channel = Channel("head_acc", "g", t, np.zeros(t.size))
    with pytest.raises(ValueError, match=r"'head_acc'.*not uniform.*resample_uniform"):
        cfc_filter(channel, 1000)


def test_too_coarse_sampling_is_an_error_and_coarse_sampling_warns():
    # The solver's default sensor period (0.01 s) cannot carry CFC 1000.
    with pytest.raises(ValueError, match=r"CFC 1000.*Nyquist.*sample at least"):
        cfc_coefficients(1000, 0.01)
    with pytest.warns(SamplingRateWarning, match="10 x CFC"):
        cfc_filter_values(np.zeros(300), 2e-4, 1000)  # 5 kHz for CFC 1000


@pytest.mark.parametrize("bad", [0, -60, math.nan, math.inf, "sixty"])
def test_bad_cfc_is_rejected(bad):
    with pytest.raises(ValueError, match="cfc must"):
        cfc_coefficients(bad, 1e-4)

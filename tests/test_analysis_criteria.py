"""Peak, HIC, 3 ms clip and AIS3+ risk against closed forms and the reference cases."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.optimize import brentq
from scipy.stats import norm

from hbexu.analysis import (
    STANDARD_GRAVITY_M_PER_S2,
    Channel,
    ais3_probability_from_hic15,
    clip_3ms,
    exceedance_level,
    hic,
    hic15,
    hic36,
    peak,
)

T = 1e-4  # 10 kHz, as CFC 1000 asks


def _pulse_channel(values: np.ndarray, time_s: np.ndarray, unit: str = "g") -> Channel:
    return Channel("head_acc_resultant", unit, time_s, values)


def _rectangle(amplitude_g: float, duration_s: float, start_s: float = 0.02, end_s: float = 0.1) -> Channel:
    t = np.arange(round(end_s / T) + 1) * T
    on = (t >= start_s - T / 2) & (t <= start_s + duration_s + T / 2)
    return _pulse_channel(np.where(on, amplitude_g, 0.0), t)


def _half_sine(amplitude_g: float, duration_s: float, start_s: float = 0.02, interval_s: float = T) -> Channel:
    t = np.arange(round(0.1 / interval_s) + 1) * interval_s
    phase = (t - start_s) / duration_s
    return _pulse_channel(np.where((phase >= 0) & (phase <= 1), amplitude_g * np.sin(np.pi * phase), 0.0), t)


# Reference (crash_analysis_conventions.md, section 2): a rectangle of 100 g held for
# d <= Tmax gives 100^2.5 d; a longer one gives 100^2.5 Tmax.
@pytest.mark.parametrize(
    ("duration_s", "window_s", "expected"),
    [(0.010, 0.015, 1000.0), (0.020, 0.015, 1500.0), (0.020, 0.036, 2000.0)],
)
def test_rectangular_pulses_give_the_reference_values(duration_s, window_s, expected):
    result = hic(_rectangle(100.0, duration_s), window_s)
    assert result.value == pytest.approx(expected, rel=1e-9)
    assert result.duration_s == pytest.approx(min(duration_s, window_s), rel=1e-9)
    # The critical window lies on the plateau.
    assert 0.02 - 1e-12 <= result.t1_s and result.t2_s <= 0.02 + duration_s + 1e-12


def test_rectangle_shorter_than_the_window_is_found_exactly():
    result = hic15(_rectangle(100.0, 0.010))
    assert result.t1_s == pytest.approx(0.020, abs=1e-12)
    assert result.t2_s == pytest.approx(0.030, abs=1e-12)
    assert result.label == "HIC15"
    assert hic36(_rectangle(100.0, 0.010)).label == "HIC36"


def _half_sine_hic(amplitude_g: float, duration_s: float) -> float:
    """Return the closed-form HIC of a half-sine: the optimum window has tan x = (5/3) x."""
    x = brentq(lambda u: math.tan(u) - 5.0 / 3.0 * u, 0.5, 1.5)
    window_s = 2.0 * duration_s * x / math.pi
    area = 2.0 * amplitude_g * duration_s / math.pi * math.sin(x)
    return window_s * (area / window_s) ** 2.5


def test_half_sine_searches_short_windows():
    exact = _half_sine_hic(150.0, 0.006)
    assert exact == pytest.approx(686, abs=1)
    result = hic15(_half_sine(150.0, 0.006))
    assert result.value == pytest.approx(exact, rel=2e-3)
    assert result.value == pytest.approx(686, abs=2)
    # The fixed-15-ms-window shortcut gives about 135; a correct search is five times that.
    fixed_window = 0.015 * (2 * 150.0 * 0.006 / math.pi / 0.015) ** 2.5
    assert fixed_window == pytest.approx(135, abs=1)
    assert result.value > 5 * fixed_window
    # Symmetric window of about 4.02 ms around the pulse centre (23 ms).
    assert 0.5 * (result.t1_s + result.t2_s) == pytest.approx(0.023, abs=T)
    assert result.duration_s == pytest.approx(0.00402, abs=T)


def test_half_sine_converges_to_the_closed_form_with_finer_sampling():
    exact = _half_sine_hic(150.0, 0.006)
    fine = hic15(_half_sine(150.0, 0.006, interval_s=1e-5)).value
    coarse = hic15(_half_sine(150.0, 0.006, interval_s=T)).value
    assert abs(fine - exact) < abs(coarse - exact)
    assert fine == pytest.approx(exact, rel=1e-4)


def _brute_force_hic(t: np.ndarray, a: np.ndarray, window_s: float) -> tuple[float, float, float]:
    best = (-1.0, 0.0, 0.0)
    for i in range(t.size):
        for j in range(i + 1, t.size):
            length = t[j] - t[i]
            if length > window_s * (1 + 1e-9):
                break
            area = float(np.sum(0.5 * (a[i:j] + a[i + 1 : j + 1]) * np.diff(t[i : j + 1])))
            value = length * (area / length) ** 2.5
            if value > best[0] + 1e-12 * abs(best[0]):
                best = (value, t[i], t[j])
    return best


@pytest.mark.parametrize("uniform", [True, False])
def test_hic_equals_brute_force_search(uniform):
    rng = np.random.default_rng(11)
    n = 120
    steps = np.full(n - 1, 1e-3) if uniform else rng.uniform(0.5e-3, 1.5e-3, n - 1)
    t = np.concatenate(([0.0], np.cumsum(steps)))
    a = np.abs(rng.normal(50.0, 30.0, n))
    value, t1, t2 = _brute_force_hic(t, a, 0.015)
    result = hic(_pulse_channel(a, t), 0.015)
    assert result.value == pytest.approx(value, rel=1e-12)
    assert (result.t1_s, result.t2_s) == (t1, t2)


def test_hic_invariants_and_units():
    rng = np.random.default_rng(3)
    t = np.arange(3000) * T
    a = np.abs(np.convolve(rng.normal(0, 80, t.size), np.ones(30) / 30, mode="same"))
    channel = _pulse_channel(a, t)
    assert hic36(channel).value >= hic15(channel).value
    in_si = _pulse_channel(a * STANDARD_GRAVITY_M_PER_S2, t, unit="m/s^2")
    assert hic15(in_si).value == pytest.approx(hic15(channel).value, rel=1e-12)
    np.testing.assert_array_equal(channel.values, a)  # input untouched


def _every_window_hic(t: np.ndarray, a: np.ndarray, window_s: float) -> tuple[float, float, float]:
    """Every window up to ``window_s``, lag by lag (vectorised over the start), as :func:`hic` searches them,
    without its bound on the starts that can win."""
    integral = np.concatenate(([0.0], np.cumsum(0.5 * (a[1:] + a[:-1]) * np.diff(t))))
    best = (-1.0, 0, 1)
    for lag in range(1, t.size):
        duration = t[lag:] - t[:-lag]
        allowed = duration <= window_s * (1 + 1e-9)
        if not allowed.any():
            break
        values = np.where(allowed, duration * (np.maximum(integral[lag:] - integral[:-lag], 0.0) / duration) ** 2.5,
                          -1.0)
        i = int(np.argmax(values))
        if values[i] > best[0]:
            best = (float(values[i]), i, lag)
    return best[0], float(t[best[1]]), float(t[best[1] + best[2]])


@pytest.mark.parametrize("uniform", [True, False])
def test_hic_of_short_pulses_in_long_records_equals_every_window(uniform):
    """hic skips the starts whose window cannot win (its average is at most its largest sample): the same
    value and window, to the last bit, as the search over every window; for pulses short against the record,
    flat tops as long as the window, zeros and lone spikes."""
    rng = np.random.default_rng(7)
    n = 6000
    steps = np.full(n - 1, T) if uniform else rng.uniform(0.5 * T, 1.5 * T, n - 1)
    t = np.concatenate(([0.0], np.cumsum(steps)))
    flat = np.where((t >= 0.2) & (t <= 0.215), 120.0, 0.0)  # a rectangle exactly 15 ms long
    records = [5.0 + 300.0 * np.exp(-(((t - 0.45) / 0.004) ** 2)) + 250.0 * np.exp(-(((t - 0.07) / 0.003) ** 2)),
               flat, np.zeros(n), np.where(rng.uniform(size=n) < 0.01, rng.uniform(0.0, 900.0, n), 0.0)]
    for a in records:
        for window_s in (0.003, 0.015, 0.036):
            result = hic(_pulse_channel(a, t), window_s)
            assert (result.value, result.t1_s, result.t2_s) == _every_window_hic(t, a, window_s)


def test_hic_rejects_wrong_input():
    t = np.arange(100) * T
    with pytest.raises(ValueError, match=r">= 0 g.*-1 g.*resultant"):
        hic15(_pulse_channel(np.full(t.size, -1.0), t))
    with pytest.raises(ValueError, match=r"scalar channel.*resultant\(\)"):
        hic15(Channel("head_acc", "g", t, np.zeros((t.size, 3))))
    with pytest.raises(ValueError, match=r"unit 'N'"):
        hic15(_pulse_channel(np.zeros(t.size), t, unit="N"))
    with pytest.raises(ValueError, match="max_window_s must be > 0 s"):
        hic(_pulse_channel(np.zeros(t.size), t), 0.0)


def _two_triangles() -> Channel:
    # Two isosceles triangles, 100 g peak, 4 ms base, vertices on the sample grid:
    # each is >= L for 4 ms (1 - L/100).
    t = np.arange(0, 0.03 + T / 2, T)
    a = np.interp(t, [0, 0.005, 0.007, 0.009, 0.015, 0.017, 0.019, 0.03], [0, 0, 100, 0, 0, 100, 0, 0])
    return _pulse_channel(a, t)


def test_3ms_clip_cumulative_and_continuous_differ_as_defined():
    channel = _two_triangles()
    cumulative = clip_3ms(channel)  # 2 x 4 ms (1 - L/100) = 3 ms -> L = 62.5 g
    continuous = clip_3ms(channel, "continuous")  # 4 ms (1 - L/100) = 3 ms -> L = 25 g
    assert cumulative.level == pytest.approx(62.5, rel=1e-9)
    assert continuous.level == pytest.approx(25.0, rel=1e-9)
    assert (cumulative.method, continuous.method) == ("cumulative", "continuous")
    assert cumulative.duration_s == 0.003 and cumulative.unit == "g"


def test_3ms_clip_of_a_half_sine_and_a_rectangle():
    # A half-sine is above A sin(pi/4) for exactly the middle half of its duration.
    for method in ("cumulative", "continuous"):
        assert clip_3ms(_half_sine(150.0, 0.006), method).level == pytest.approx(150 * math.sqrt(0.5), rel=1e-4)
        assert clip_3ms(_rectangle(100.0, 0.010), method).level == pytest.approx(100.0, rel=1e-12)


def test_continuous_clip_never_exceeds_cumulative():
    rng = np.random.default_rng(5)
    t = np.arange(2000) * T
    channel = _pulse_channel(np.abs(rng.normal(40, 20, t.size)), t)
    for duration_s in (0.001, 0.003, 0.01):
        assert (
            exceedance_level(channel, duration_s, "continuous").level
            <= exceedance_level(channel, duration_s, "cumulative").level
        )


def test_clip_rejects_wrong_input():
    with pytest.raises(ValueError, match="method must be 'cumulative' or 'continuous'"):
        clip_3ms(_two_triangles(), "longest")  # type: ignore[arg-type]
    short = _pulse_channel(np.ones(10), np.arange(10) * T)
    with pytest.raises(ValueError, match="shorter than duration_s"):
        clip_3ms(short)


def test_peak_and_time_of_peak():
    t = np.arange(6) * T
    channel = Channel("neck_force_x", "N", t, [0.0, 5.0, -9.0, 9.0, 2.0, 1.0])
    largest = peak(channel)
    assert (largest.value, largest.time_s, largest.index, largest.unit) == (9.0, t[3], 3, "N")
    by_magnitude = peak(channel, absolute=True)
    assert (by_magnitude.value, by_magnitude.index) == (-9.0, 2)  # first occurrence, sign kept


def test_ais3_risk_curve():
    median = math.exp(7.45231)
    assert ais3_probability_from_hic15(median) == pytest.approx(0.5, abs=1e-12)
    expected = norm.cdf((math.log(700.0) - 7.45231) / 0.73998)
    assert ais3_probability_from_hic15(700.0) == pytest.approx(expected, rel=1e-12)
    assert ais3_probability_from_hic15(700.0) == pytest.approx(0.1116, abs=1e-4)
    assert ais3_probability_from_hic15(0.0) == 0.0
    values = [ais3_probability_from_hic15(h) for h in (100, 500, 1000, 1700, 5000)]
    assert values == sorted(values) and 0.0 < values[0] and values[-1] < 1.0
    result = hic15(_rectangle(100.0, 0.010))
    assert ais3_probability_from_hic15(result) == pytest.approx(ais3_probability_from_hic15(1000.0))
    with pytest.raises(ValueError, match="defined for HIC15, got a HIC36"):
        ais3_probability_from_hic15(hic36(_rectangle(100.0, 0.010)))
    with pytest.raises(ValueError, match=">= 0"):
        ais3_probability_from_hic15(-1.0)

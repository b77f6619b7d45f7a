"""Injury criteria on filtered channels: peak, HIC, 3 ms clip, AIS3+ risk.

Inputs are scalar channels (shape (N,)): take ``.resultant()`` of filtered
components first. Acceleration channels in ``"g"`` are used as they are;
``"m/s^2"`` is converted with standard gravity 9.80665 m/s^2.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

import numpy as np

from hbexu.analysis import _checks
from hbexu.analysis.signals import Channel
from hbexu.errors import HbexuInputError
from hbexu.units import STANDARD_GRAVITY_M_S2

#: Standard acceleration of gravity, m/s^2 (1 g; :data:`hbexu.units.STANDARD_GRAVITY_M_S2`).
STANDARD_GRAVITY_M_PER_S2 = STANDARD_GRAVITY_M_S2
#: Longest HIC window of HIC15, s.
HIC15_WINDOW_S = 0.015
#: Longest HIC window of HIC36, s.
HIC36_WINDOW_S = 0.036

# Units accepted for acceleration and their factor to g; a tuple, so nothing can change it.
_ACCELERATION_UNITS_TO_G = (
    ("g", 1.0),
    ("m/s^2", 1.0 / STANDARD_GRAVITY_M_PER_S2),
    ("m/s2", 1.0 / STANDARD_GRAVITY_M_PER_S2),
    ("m/s**2", 1.0 / STANDARD_GRAVITY_M_PER_S2),
)

# Relative slack on window lengths, so that a window of exactly Tmax on a
# rounded time grid (0.015 / 1e-4 = 150.00000000000003) is not left out.
_WINDOW_RTOL = 1e-9

ClipMethod = Literal["cumulative", "continuous"]


def _scalar_values(channel: Channel, criterion: str) -> np.ndarray:
    if channel.n_components != 1:
        raise HbexuInputError(
            f"{criterion} needs a scalar channel, but {channel.name!r} has shape "
            f"{channel.values.shape}; pass channel.resultant() or channel.component(...)"
        )
    return channel.values


def _acceleration_g(channel: Channel, criterion: str) -> np.ndarray:
    values = _scalar_values(channel, criterion)
    unit = channel.unit.strip().replace(" ", "")
    for name, factor in _ACCELERATION_UNITS_TO_G:
        if unit.lower() == name:
            return values * factor
    allowed = ", ".join(repr(name) for name, _ in _ACCELERATION_UNITS_TO_G)
    raise HbexuInputError(
        f"{criterion} needs an acceleration in g or m/s^2, but channel {channel.name!r} has unit "
        f"{channel.unit!r} (allowed: {allowed})"
    )


@dataclass(frozen=True)
class Peak:
    """Peak of a signal.

    Attributes
    ----------
    value : float
        Peak value in `unit` (signed, also when found by magnitude).
    time_s : float
        Time of the peak, s (first occurrence).
    index : int
        Sample index of the peak.
    unit : str
        Unit of `value`.
    """

    value: float
    time_s: float
    index: int
    unit: str


def peak(channel: Channel, *, absolute: bool = False) -> Peak:
    """Return the peak value of a scalar channel and when it occurs.

    Parameters
    ----------
    channel : Channel
        Scalar signal, shape (N,).
    absolute : bool, optional
        If True, find the largest magnitude (for signed components such as a
        neck force); the reported value keeps its sign. Default: largest value.

    Returns
    -------
    Peak
        First occurrence of the peak.
    """
    values = _scalar_values(channel, "peak")
    index = int(np.argmax(np.abs(values) if absolute else values))
    return Peak(
        value=float(values[index]),
        time_s=float(channel.time_s[index]),
        index=index,
        unit=channel.unit,
    )


@dataclass(frozen=True)
class HicResult:
    """Head Injury Criterion and its critical interval.

    Attributes
    ----------
    value : float
        HIC, dimensionless by convention (acceleration in g, time in s).
    t1_s, t2_s : float
        Start and end of the window that maximises HIC, s.
    max_window_s : float
        Longest window searched, s (0.015 for HIC15, 0.036 for HIC36).
    """

    value: float
    t1_s: float
    t2_s: float
    max_window_s: float

    @property
    def duration_s(self) -> float:
        """Length t2 - t1 of the critical window, s."""
        return self.t2_s - self.t1_s

    @property
    def label(self) -> str:
        """Conventional name, e.g. ``"HIC15"`` for a 15 ms window."""
        return f"HIC{self.max_window_s * 1000.0:g}"


def hic(channel: Channel, max_window_s: float = HIC15_WINDOW_S) -> HicResult:
    """Head Injury Criterion with an exact search over every window up to `max_window_s`.

    HIC = max over t1 < t2, t2 - t1 <= Tmax of
    (t2 - t1) * [ integral_{t1}^{t2} a dt / (t2 - t1) ]^2.5.

    Parameters
    ----------
    channel : Channel
        Resultant head-CG acceleration, shape (N,), unit ``"g"`` or
        ``"m/s^2"``, filtered with CFC 1000, >= 0 everywhere. Need not be
        uniformly sampled.
    max_window_s : float, optional
        Longest window Tmax, s; default 0.015 (HIC15).

    Returns
    -------
    HicResult
        HIC and the window [t1, t2]; on ties the shortest, then the earliest
        window is reported.

    Notes
    -----
    The integral is the cumulative trapezoid rule over the samples; t1 and t2
    run over every pair of samples no more than Tmax apart (every lag, not only
    windows of exactly Tmax, which undervalues short pulses). Starts whose window
    cannot win (its average is at most its largest sample) are skipped; cost
    O(N L) at worst for L samples per Tmax, a few ms for a 3 s record at 10 kHz
    with one head impact.
    """
    accel_g = _acceleration_g(channel, "HIC")
    window_s = _checks.positive_number(max_window_s, "max_window_s", "s")
    if np.any(accel_g < 0.0):
        index = int(np.argmin(accel_g))
        raise HbexuInputError(
            f"HIC needs a resultant acceleration >= 0 g, but channel {channel.name!r} has "
            f"{accel_g[index]:.6g} g at t = {channel.time_s[index]!r} s; filter the components, "
            "then take the resultant"
        )
    t = channel.time_s
    integral_g_s = np.concatenate(([0.0], np.cumsum(0.5 * (accel_g[1:] + accel_g[:-1]) * np.diff(t))))
    limit_s = window_s * (1.0 + _WINDOW_RTOL)
    last = np.searchsorted(t, t + limit_s, side="right") - 1  # the last sample of the longest window from each
    starts = _possible_window_starts(t, accel_g, integral_g_s, limit_s, last)

    # every lag up to the longest window from any start, a block of lags at a time as one (lags, starts) table:
    # its first largest entry in (lag, start) order is the shortest, then earliest of the best windows
    longest = int((last[starts] - starts).max(initial=0))
    best_value, best_i, best_lag = -1.0, 0, 1
    for first in range(1, longest + 1, _LAG_BLOCK):
        lags = np.arange(first, min(first + _LAG_BLOCK, longest + 1))
        values = _window_hic(t, integral_g_s, starts[None, :], lags[:, None], limit_s)
        row, column = divmod(int(np.argmax(values)), values.shape[1])
        if values[row, column] > best_value:
            best_value, best_i, best_lag = float(values[row, column]), int(starts[column]), int(lags[row])
    return HicResult(
        value=best_value,
        t1_s=float(t[best_i]),
        t2_s=float(t[best_i + best_lag]),
        max_window_s=window_s,
    )


#: lags of the HIC search evaluated together (a table of this many rows by the possible starts)
_LAG_BLOCK = 64


def _window_hic(t: np.ndarray, integral_g_s: np.ndarray, starts: np.ndarray, lag: np.ndarray | int,
                limit_s: float) -> np.ndarray:
    """HIC of the windows of ``lag`` samples from ``starts`` (arrays that broadcast); -1 for those longer than
    ``limit_s`` or running past the record."""
    end = starts + lag
    inside = end < t.size
    end = np.where(inside, end, starts)
    duration_s = t[end] - t[starts]
    # Clip rounding noise of the cumulative sum, so flat zero stretches give 0, not NaN.
    area_g_s = np.maximum(integral_g_s[end] - integral_g_s[starts], 0.0)
    with np.errstate(divide="ignore", invalid="ignore"):
        value = duration_s * (area_g_s / duration_s) ** 2.5
    return np.where(inside & (duration_s <= limit_s), value, -1.0)


def _possible_window_starts(t: np.ndarray, accel_g: np.ndarray, integral_g_s: np.ndarray,
                            limit_s: float, last: np.ndarray) -> np.ndarray:
    """The samples at which a window with the largest HIC can start (indices, ascending); ``last`` is the last
    sample of the longest window from each sample.

    A window's average is at most the largest sample in it, so a window from t1 is worth at most
    ``limit_s * M(t1)^2.5``, M(t1) the largest sample up to ``limit_s`` later; a start whose bound is below the
    HIC of some window (here the best window of about half the limit) cannot win, nor tie. The windows that are
    left are evaluated exactly as all would be: the result is the same, found in a fraction of the time when
    the pulse is short against the record."""
    n = t.size
    if n < 3:
        return np.arange(n)
    count = last - np.arange(n) + 1
    level = np.floor(np.log2(count)).astype(np.int64)
    # running maxima of 2^k samples from each sample, level by level (one level in memory): M(t1) is the larger
    # of the two that cover its window
    largest = np.empty(n)
    running = accel_g
    for k in range(int(level.max()) + 1):
        at = np.flatnonzero(level == k)
        largest[at] = np.maximum(running[at], running[last[at] - 2 ** k + 1])
        width = 2 ** k
        if width < n:
            running = np.concatenate([np.maximum(running[:-width], running[width:]), running[-width:]])
    # a lower bound of the best: the best window of the lag of about half the limit
    lag = max(1, int(np.median(count - 1)) // 2)
    found = _window_hic(t, integral_g_s, np.arange(n - lag), lag, limit_s)
    # (the margin covers the rounding of the cumulative integral: a flat window's average may exceed its largest
    # sample by an ulp)
    return np.flatnonzero(limit_s * largest ** 2.5 >= (1.0 - 1e-9) * found.max())


def hic15(channel: Channel) -> HicResult:
    """HIC with windows up to 15 ms (FMVSS 208, GTR 9, UN R127); see :func:`hic`."""
    return hic(channel, HIC15_WINDOW_S)


def hic36(channel: Channel) -> HicResult:
    """HIC with windows up to 36 ms; see :func:`hic`."""
    return hic(channel, HIC36_WINDOW_S)


def ais3_probability_from_hic15(hic15_value: float | HicResult) -> float:
    """Probability of an AIS3+ head injury from HIC15 (NHTSA risk curve).

    P(AIS3+) = Phi((ln HIC15 - 7.45231) / 0.73998), Phi the standard normal
    cumulative distribution (``injury_criteria.toml``, ``hic.risk.ais3plus_lognormal``;
    other curves: :func:`hbexu.analysis.injury_data.risk_curve`).

    Parameters
    ----------
    hic15_value : float or HicResult
        HIC15, >= 0. A :class:`HicResult` must come from a 15 ms window.

    Returns
    -------
    float
        Probability in [0, 1]; 0 for HIC15 = 0.
    """
    if isinstance(hic15_value, HicResult):
        if not math.isclose(hic15_value.max_window_s, HIC15_WINDOW_S, rel_tol=1e-9):
            raise HbexuInputError(
                f"the AIS3+ risk curve is defined for HIC15, got a {hic15_value.label} result "
                f"(max_window_s = {hic15_value.max_window_s!r} s)"
            )
        value = hic15_value.value
    else:
        value = _checks.finite_number(hic15_value, "hic15_value")
    if value < 0:
        raise HbexuInputError(f"hic15_value must be >= 0, got {value!r}")
    from hbexu.analysis.injury_data import risk_curve

    return risk_curve("hic.risk.ais3plus_lognormal").probability(value)


@dataclass(frozen=True)
class ClipResult:
    """Highest level that a signal reaches or exceeds for a given time.

    Attributes
    ----------
    level : float
        Clip level in `unit` (for the 3 ms clip: the "3 ms clip" value).
    duration_s : float
        Required time at or above `level`, s (0.003 for the 3 ms clip).
    method : {"cumulative", "continuous"}
        ``"cumulative"``: total time over all intervals, the FMVSS 208 wording
        ("intervals whose cumulative duration is not more than 3 ms");
        ``"continuous"``: one single interval.
    unit : str
        Unit of `level`.
    """

    level: float
    duration_s: float
    method: ClipMethod
    unit: str


def _time_at_or_above_s(t: np.ndarray, a: np.ndarray, level: float) -> float:
    """Total time that the piecewise-linear signal is >= level, s."""
    dt = np.diff(t)
    lo = np.minimum(a[:-1], a[1:])
    hi = np.maximum(a[:-1], a[1:])
    whole = lo >= level
    crossing = (lo < level) & (hi > level)
    fraction = (hi[crossing] - level) / (hi[crossing] - lo[crossing])
    return float(dt[whole].sum() + (dt[crossing] * fraction).sum())


def _longest_interval_at_or_above_s(t: np.ndarray, a: np.ndarray, level: float) -> float:
    """Longest single interval that the piecewise-linear signal is >= level, s."""
    above = a >= level
    if not above.any():
        return 0.0
    edges = np.diff(np.concatenate(([0], above.astype(np.int8), [0])))
    first = np.flatnonzero(edges == 1)
    last = np.flatnonzero(edges == -1) - 1
    length = t[last] - t[first]
    # Each run extends into the neighbouring segments up to the level crossing.
    left = first > 0
    i = first[left]
    length[left] += (t[i] - t[i - 1]) * (a[i] - level) / (a[i] - a[i - 1])
    right = last < a.size - 1
    j = last[right]
    length[right] += (t[j + 1] - t[j]) * (a[j] - level) / (a[j] - a[j + 1])
    return float(length.max())


def exceedance_level(channel: Channel, duration_s: float, method: ClipMethod = "cumulative") -> ClipResult:
    """Highest level that a scalar channel reaches or exceeds for `duration_s`.

    Parameters
    ----------
    channel : Channel
        Scalar signal, shape (N,), linearly interpolated between samples.
    duration_s : float
        Required time at or above the level, s; > 0 and not longer than the record.
    method : {"cumulative", "continuous"}, optional
        Total time over all intervals (default) or one single interval.

    Returns
    -------
    ClipResult

    Notes
    -----
    The time at or above a level never grows with the level, so the level is
    found by bisection to floating-point resolution; each step is one
    vectorised pass over the samples.
    """
    a = _scalar_values(channel, "exceedance_level")
    required_s = _checks.positive_number(duration_s, "duration_s", "s")
    if method == "cumulative":
        time_above = _time_at_or_above_s
    elif method == "continuous":
        time_above = _longest_interval_at_or_above_s
    else:
        raise HbexuInputError(f"method must be 'cumulative' or 'continuous', got {method!r}")
    t = channel.time_s
    if channel.duration_s < required_s:
        raise HbexuInputError(
            f"channel {channel.name!r} spans {channel.duration_s!r} s, shorter than duration_s = {required_s!r} s"
        )
    # Relative slack so that a plateau lasting exactly duration_s counts despite rounding.
    threshold_s = required_s * (1.0 - 1e-12)
    low, high = float(a.min()), float(a.max())
    if time_above(t, a, high) >= threshold_s:
        low = high
    else:
        for _ in range(200):
            middle = 0.5 * (low + high)
            if middle <= low or middle >= high:
                break
            if time_above(t, a, middle) >= threshold_s:
                low = middle
            else:
                high = middle
    return ClipResult(level=low, duration_s=required_s, method=method, unit=channel.unit)


def clip_3ms(channel: Channel, method: ClipMethod = "cumulative") -> ClipResult:
    """Return the 3 ms clip: the highest level reached or exceeded for 3 ms.

    Parameters
    ----------
    channel : Channel
        Resultant acceleration (thorax: CFC 180), shape (N,).
    method : {"cumulative", "continuous"}, optional
        ``"cumulative"`` (default, FMVSS 208 wording): 3 ms in total over any
        number of intervals. ``"continuous"``: one interval of 3 ms. The
        continuous value is never higher than the cumulative one.

    Returns
    -------
    ClipResult
        Labelled with the method used.
    """
    return exceedance_level(channel, 0.003, method)

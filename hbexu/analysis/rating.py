"""ISO/TS 18571 objective rating of a simulation curve against a test curve.

Four scores in [0, 1] and their weighted sum R:

- corridor Z: share of samples inside a corridor around the test curve, with a
  transition zone between an inner (5 % of max |T|) and outer (50 %) half-width;
- phase EP: the time shift that maximises the Pearson correlation, scored
  against a limit of 20 % of the record;
- magnitude EM: relative L1 error after dynamic time warping (DTW) of the
  phase-aligned curves;
- slope ES: relative L1 error of the smoothed derivatives of the
  phase-aligned curves.

R = 0.4 Z + 0.2 EP + 0.2 EM + 0.2 ES, graded excellent (> 0.94),
good (> 0.80), fair (> 0.58) or poor.

Both curves must be on the same uniform grid (10 kHz in the standard) and
filtered beforehand. :func:`iso18571_rating` resamples two channels onto a
common grid; :func:`iso18571_rating_values` takes the sample arrays.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike

from hbexu.analysis import _checks
from hbexu.analysis.signals import Channel, resample_uniform
from hbexu.errors import HbexuInputError

Grade = Literal["excellent", "good", "fair", "poor"]

# Smoothing window of the slope score, samples (shorter, centred windows at the ends).
_SLOPE_SMOOTHING_SAMPLES = 9


@dataclass(frozen=True)
class Iso18571Parameters:
    """Parameters of the ISO/TS 18571 rating; the defaults are those of the standard.

    Attributes
    ----------
    corridor_inner : float
        a0, inner corridor half-width relative to max |T|.
    corridor_outer : float
        b0, outer corridor half-width relative to max |T|; > a0.
    corridor_exponent : float
        kz, exponent of the transition zone.
    max_shift_fraction : float
        eP*, largest time shift tried and limit of the phase score, relative to N.
    phase_exponent : float
        kP.
    magnitude_error_limit : float
        eM*, relative magnitude error at which EM reaches 0.
    magnitude_exponent : float
        kM.
    dtw_band_fraction : float
        Sakoe-Chiba band of the DTW relative to the aligned length n:
        the warping path keeps ``|i - j| < ceil(fraction * n)``.
    slope_error_limit : float
        eS*, relative slope error at which ES reaches 0.
    weights : tuple of 4 float
        Weights of Z, EP, EM, ES; they sum to 1.
    """

    corridor_inner: float = 0.05
    corridor_outer: float = 0.5
    corridor_exponent: float = 2.0
    max_shift_fraction: float = 0.2
    phase_exponent: float = 1.0
    magnitude_error_limit: float = 0.5
    magnitude_exponent: float = 1.0
    dtw_band_fraction: float = 0.1
    slope_error_limit: float = 2.0
    weights: tuple[float, float, float, float] = (0.4, 0.2, 0.2, 0.2)

    def __post_init__(self) -> None:
        for name in (
            "corridor_inner",
            "corridor_outer",
            "corridor_exponent",
            "phase_exponent",
            "magnitude_error_limit",
            "magnitude_exponent",
            "slope_error_limit",
        ):
            _checks.positive_number(getattr(self, name), name)
        if not self.corridor_inner < self.corridor_outer:
            raise HbexuInputError(
                f"corridor_inner must be < corridor_outer, got {self.corridor_inner!r} and {self.corridor_outer!r}"
            )
        for name in ("max_shift_fraction", "dtw_band_fraction"):
            value = _checks.positive_number(getattr(self, name), name)
            if value >= 1.0:
                raise HbexuInputError(f"{name} must be in (0, 1), got {value!r}")
        weights = tuple(_checks.finite_number(w, "weight") for w in self.weights)
        if len(weights) != 4 or min(weights) < 0 or not math.isclose(sum(weights), 1.0, abs_tol=1e-12):
            raise HbexuInputError(f"weights must be 4 numbers >= 0 (Z, EP, EM, ES) summing to 1, got {self.weights!r}")
        object.__setattr__(self, "weights", weights)


@dataclass(frozen=True)
class Iso18571Rating:
    """Result of an ISO/TS 18571 rating; every score is in [0, 1].

    Attributes
    ----------
    corridor : float
        Corridor score Z.
    phase : float
        Phase score EP.
    magnitude : float
        Magnitude score EM.
    slope : float
        Slope score ES.
    overall : float
        Weighted rating R.
    grade : {"excellent", "good", "fair", "poor"}
        Grade of R.
    phase_shift_samples : int
        Shift n that maximised the correlation; > 0 when the simulation lags
        (is late against) the test.
    n_samples : int
        Number N of samples rated.
    magnitude_error : float
        Relative L1 error of the warped curves.
    slope_error : float
        Relative L1 error of the smoothed derivatives.
    """

    corridor: float
    phase: float
    magnitude: float
    slope: float
    overall: float
    grade: Grade
    phase_shift_samples: int
    n_samples: int
    magnitude_error: float
    slope_error: float


def iso18571_grade(overall: float) -> Grade:
    """Grade an overall rating: excellent > 0.94, good > 0.80, fair > 0.58, else poor."""
    value = _checks.finite_number(overall, "overall")
    if value > 0.94:
        return "excellent"
    if value > 0.80:
        return "good"
    if value > 0.58:
        return "fair"
    return "poor"


def _corridor_score(test: np.ndarray, sim: np.ndarray, p: Iso18571Parameters) -> float:
    t_norm = float(np.max(np.abs(test)))
    inner = p.corridor_inner * t_norm
    outer = p.corridor_outer * t_norm
    deviation = np.abs(sim - test)
    transition = np.clip((outer - deviation) / (outer - inner), 0.0, 1.0) ** p.corridor_exponent
    score = np.where(deviation < inner, 1.0, np.where(deviation > outer, 0.0, transition))
    return float(score.mean())


def _pearson(x: np.ndarray, y: np.ndarray) -> float:
    xc = x - x.mean()
    yc = y - y.mean()
    denominator = math.sqrt(float(np.dot(xc, xc)) * float(np.dot(yc, yc)))
    return float(np.dot(xc, yc)) / denominator if denominator > 0 else -math.inf


def _best_shift(test: np.ndarray, sim: np.ndarray, max_shift: int) -> int:
    """Shift n of sim against test with the largest correlation, smallest |n| on ties.

    n > 0 compares sim[n:] with test[:-n] (sim late); n < 0 compares
    sim[:n] with test[-n:] (sim early). At equal |n| the positive shift is
    tried first.
    """
    best_rho, best_n = _pearson(test, sim), 0
    for m in range(1, max_shift + 1):
        for n in (m, -m):
            if n > 0:
                rho = _pearson(test[:-n], sim[n:])
            else:
                rho = _pearson(test[-n:], sim[:n])
            if rho > best_rho:  # strictly greater keeps the smallest shift on ties
                best_rho, best_n = rho, n
    return best_n


def _shifted(test: np.ndarray, sim: np.ndarray, n: int) -> tuple[np.ndarray, np.ndarray]:
    if n > 0:
        return test[:-n], sim[n:]
    if n < 0:
        return test[-n:], sim[:n]
    return test, sim


def dtw_warping_path(x: ArrayLike, y: ArrayLike, band: int) -> tuple[np.ndarray, np.ndarray]:
    """Optimal dynamic-time-warping path of two equally long curves within a band.

    Squared-difference cost, steps (i-1, j), (i, j-1), (i-1, j-1) of weight
    1, from (0, 0) to (n-1, n-1), cells restricted to ``|i - j| <= band``
    (Sakoe-Chiba band).

    Parameters
    ----------
    x, y : (n,) array_like of float
        Curves to warp.
    band : int
        Half-width of the band, samples; >= 0 (0 forces the diagonal).

    Returns
    -------
    i, j : (L,) numpy.ndarray of int
        Indices into x and y along the path, from (0, 0) to (n-1, n-1).

    Notes
    -----
    The accumulated cost is filled one anti-diagonal at a time (each cell
    depends only on the two previous anti-diagonals), vectorised over the
    at most band + 1 cells of each; memory is n (2 band + 1) floats. On equal
    accumulated cost, backtracking prefers the diagonal step, then (i-1, j),
    then (i, j-1).
    """
    xa = np.asarray(x, dtype=float)
    ya = np.asarray(y, dtype=float)
    if xa.ndim != 1 or xa.shape != ya.shape or xa.size < 1:
        raise HbexuInputError(f"x and y must be 1-D of equal length >= 1, got {xa.shape} and {ya.shape}")
    if isinstance(band, bool) or not isinstance(band, (int, np.integer)) or band < 0:
        raise HbexuInputError(f"band must be an integer >= 0 samples, got {band!r}")
    n = xa.size
    r = min(int(band), n - 1)
    width = 2 * r + 1
    # acc[i + 1, (j - i + r) + 1]: one row of inf above row 0 and one inf column each side
    # of the band, so every neighbour lookup is in bounds and out-of-band cells cost inf.
    acc = np.full((n + 1, width + 2), np.inf)
    for s in range(2 * n - 1):
        i_lo = max(0, s - (n - 1), -((r - s) // 2))  # ceil((s - r) / 2)
        i_hi = min(n - 1, s, (s + r) // 2)
        i = np.arange(i_lo, i_hi + 1)
        j = s - i
        col = j - i + r + 1
        cost = (xa[i] - ya[j]) ** 2
        if s == 0:
            acc[1, r + 1] = cost[0]
            continue
        previous = np.minimum(
            np.minimum(acc[i, col], acc[i, col + 1]),  # (i-1, j-1) and (i-1, j)
            acc[i + 1, col - 1],  # (i, j-1)
        )
        acc[i + 1, col] = cost + previous

    path_i = [n - 1]
    path_j = [n - 1]
    i_c, j_c = n - 1, n - 1
    while i_c > 0 or j_c > 0:
        c = j_c - i_c + r + 1
        diagonal = acc[i_c, c] if i_c > 0 and j_c > 0 else np.inf
        up = acc[i_c, c + 1] if i_c > 0 else np.inf
        left = acc[i_c + 1, c - 1] if j_c > 0 else np.inf
        if diagonal <= up and diagonal <= left:
            i_c, j_c = i_c - 1, j_c - 1
        elif up <= left:
            i_c -= 1
        else:
            j_c -= 1
        path_i.append(i_c)
        path_j.append(j_c)
    return np.array(path_i[::-1]), np.array(path_j[::-1])


def _smoothed_derivative(x: np.ndarray) -> np.ndarray:
    """Central differences smoothed by a centred 9-point moving average (shorter at the ends).

    Per sample; the sampling interval cancels in the relative slope error.
    """
    d = np.gradient(x)
    half = _SLOPE_SMOOTHING_SAMPLES // 2
    n = d.size
    k = np.arange(n)
    half_width = np.minimum(np.minimum(k, n - 1 - k), half)
    cumulative = np.concatenate(([0.0], np.cumsum(d)))
    return (cumulative[k + half_width + 1] - cumulative[k - half_width]) / (2 * half_width + 1)


def _ramp_score(error: float, limit: float, exponent: float) -> float:
    if error <= 0.0:
        return 1.0
    if error >= limit:
        return 0.0
    return ((limit - error) / limit) ** exponent


def iso18571_rating_values(
    test: ArrayLike,
    simulation: ArrayLike,
    parameters: Iso18571Parameters | None = None,
) -> Iso18571Rating:
    """Rate a simulation curve against a test curve sampled on the same uniform grid.

    Parameters
    ----------
    test : (N,) array_like of float
        Test (reference) curve T, any unit.
    simulation : (N,) array_like of float
        Simulation (comparison) curve C, same unit and grid.
    parameters : Iso18571Parameters, optional
        Defaults of ISO/TS 18571.

    Returns
    -------
    Iso18571Rating

    Raises
    ------
    HbexuInputError
        If the curves differ in length, are too short, are not finite, or the
        test curve is constant (its corridor, correlation and slope are then
        undefined).

    Notes
    -----
    Z uses the curves as given; EM and ES use the curves shifted by the best
    phase shift and truncated to their overlap. ISO/TS 18571 rates at 10 kHz.
    """
    p = Iso18571Parameters() if parameters is None else parameters
    t = np.array(test, dtype=float)
    c = np.array(simulation, dtype=float)
    if t.ndim != 1 or c.shape != t.shape:
        raise HbexuInputError(f"test and simulation must be 1-D of equal length, got {t.shape} and {c.shape}")
    n = t.size
    if n < 10:
        raise HbexuInputError(f"the rating needs at least 10 samples, got {n}")
    if not (np.all(np.isfinite(t)) and np.all(np.isfinite(c))):
        raise HbexuInputError("test and simulation must be finite")
    if np.ptp(t) == 0.0:
        raise HbexuInputError("the test curve is constant; its ISO/TS 18571 rating is undefined")

    corridor = _corridor_score(t, c, p)

    limit_samples = p.max_shift_fraction * n
    shift = _best_shift(t, c, int(math.floor(limit_samples)))
    phase = _ramp_score(abs(shift), limit_samples, p.phase_exponent)
    t_shifted, c_shifted = _shifted(t, c, shift)

    length = t_shifted.size
    band = max(int(math.ceil(p.dtw_band_fraction * length)) - 1, 0)
    i, j = dtw_warping_path(c_shifted, t_shifted, band)
    c_warped, t_warped = c_shifted[i], t_shifted[j]
    t_warped_norm = float(np.abs(t_warped).sum())
    magnitude_error = float(np.abs(c_warped - t_warped).sum()) / t_warped_norm if t_warped_norm > 0 else math.inf
    magnitude = _ramp_score(magnitude_error, p.magnitude_error_limit, p.magnitude_exponent)

    dt_test = _smoothed_derivative(t_shifted)
    dt_sim = _smoothed_derivative(c_shifted)
    slope_norm = float(np.abs(dt_test).sum())
    slope_error = float(np.abs(dt_sim - dt_test).sum()) / slope_norm if slope_norm > 0 else math.inf
    slope = _ramp_score(slope_error, p.slope_error_limit, 1.0)

    w_z, w_p, w_m, w_s = p.weights
    overall = w_z * corridor + w_p * phase + w_m * magnitude + w_s * slope
    return Iso18571Rating(
        corridor=corridor,
        phase=phase,
        magnitude=magnitude,
        slope=slope,
        overall=overall,
        grade=iso18571_grade(overall),
        phase_shift_samples=shift,
        n_samples=n,
        magnitude_error=magnitude_error,
        slope_error=slope_error,
    )


def iso18571_rating(
    test: Channel,
    simulation: Channel,
    *,
    sample_interval_s: float = 1e-4,
    parameters: Iso18571Parameters | None = None,
) -> Iso18571Rating:
    """Rate a simulation channel against a test channel (ISO/TS 18571).

    Both channels are linearly resampled onto a common uniform grid over the
    time range they share.

    Parameters
    ----------
    test : Channel
        Test (reference) signal, shape (N,), filtered.
    simulation : Channel
        Simulation signal, shape (M,), same unit, filtered.
    sample_interval_s : float, optional
        Interval of the common grid, s; default 1e-4 (10 kHz, as the standard asks).
    parameters : Iso18571Parameters, optional
        Defaults of ISO/TS 18571.

    Returns
    -------
    Iso18571Rating
    """
    for channel in (test, simulation):
        if channel.n_components != 1:
            raise HbexuInputError(
                f"the rating needs scalar channels, but {channel.name!r} has shape "
                f"{channel.values.shape}; pass .resultant() or .component(...)"
            )
    if test.unit != simulation.unit:
        raise HbexuInputError(
            f"test {test.name!r} is in {test.unit!r} but simulation {simulation.name!r} is in "
            f"{simulation.unit!r}; convert one first"
        )
    start_s = max(float(test.time_s[0]), float(simulation.time_s[0]))
    end_s = min(float(test.time_s[-1]), float(simulation.time_s[-1]))
    if not start_s < end_s:
        raise HbexuInputError(f"test {test.name!r} and simulation {simulation.name!r} share no time range")
    test_grid = resample_uniform(test, sample_interval_s, start_s=start_s, end_s=end_s)
    sim_grid = resample_uniform(simulation, sample_interval_s, start_s=start_s, end_s=end_s)
    return iso18571_rating_values(test_grid.values, sim_grid.values, parameters)

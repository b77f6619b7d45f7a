"""Named, validated time series (channels) and uniform resampling.

A :class:`Channel` is what every other analysis function takes: a name, a unit,
strictly increasing sample times in seconds and one value (shape ``(N,)``) or
three components (shape ``(N, 3)``) per sample. Its arrays are read-only
copies, so no analysis step can change a channel behind another's back; a
channel built on an array another channel holds (its time axis, its values)
shares it, checked once: the 85 channels of a run share one time axis.
"""

from __future__ import annotations

import math
import weakref
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from hbexu.analysis import _checks
from hbexu.errors import HbexuInputError

#: Relative tolerance on the sample spacing below which sampling counts as
#: uniform. Solver output times carry rounding of order 1e-15 relative; a
#: genuinely irregular grid differs by far more.
UNIFORM_RTOL = 1e-6


#: the read-only time axes and values that channels hold, by id (they are checked and cannot be written: a channel
#: built on one shares it instead of copying and checking it again)
_HELD_TIMES: weakref.WeakValueDictionary[int, np.ndarray] = weakref.WeakValueDictionary()
_HELD_VALUES: weakref.WeakValueDictionary[int, np.ndarray] = weakref.WeakValueDictionary()


def _held(array: object, held: weakref.WeakValueDictionary[int, np.ndarray]) -> bool:
    """Whether ``array`` is one that a channel holds, still read-only (a caller that made it writable again may
    have changed it)."""
    return isinstance(array, np.ndarray) and held.get(id(array)) is array and not array.flags.writeable


def _as_float_array(values: ArrayLike, what: str) -> np.ndarray:
    try:
        array = np.array(values, dtype=float)  # np.array copies: the caller keeps its own
    except (TypeError, ValueError) as error:
        raise HbexuInputError(f"{what} must be numeric, got {values!r:.60}") from error
    return array


def uniform_sample_interval_s(time_s: ArrayLike, rtol: float = UNIFORM_RTOL) -> float:
    """Return the sampling interval of a uniformly sampled time axis.

    Parameters
    ----------
    time_s : (N,) array_like of float
        Strictly increasing sample times, s. N >= 2.
    rtol : float, optional
        Largest allowed deviation of any sample spacing from the mean spacing,
        relative to the mean spacing.

    Returns
    -------
    float
        Mean sampling interval ``(time_s[-1] - time_s[0]) / (N - 1)``, s.

    Raises
    ------
    HbexuInputError
        If the time axis has fewer than two samples, is not strictly increasing
        or is not uniform within `rtol`.
    """
    t = _as_float_array(time_s, "time_s")
    if t.ndim != 1 or t.size < 2:
        raise HbexuInputError(f"time_s must be 1-D with at least 2 samples, got shape {t.shape}")
    steps = np.diff(t)
    if not np.all(steps > 0):
        raise HbexuInputError("time_s must be strictly increasing")
    interval_s = float((t[-1] - t[0]) / (t.size - 1))
    deviation = float(np.max(np.abs(steps - interval_s)))
    if deviation > rtol * interval_s:
        raise HbexuInputError(
            f"sampling is not uniform: spacing deviates by up to {deviation:.3g} s from the "
            f"mean interval {interval_s:.6g} s (allowed {rtol:g} relative); "
            "use resample_uniform() first"
        )
    return interval_s


@dataclass(frozen=True, eq=False)
class Channel:
    """A named time series: one signal or three components sampled in time.

    Parameters
    ----------
    name : str
        Non-empty, single-line name, e.g. ``"head_cg_acceleration"``.
    unit : str
        Non-empty, single-line unit of `values`, e.g. ``"g"``, ``"m/s^2"``,
        ``"N"``.
    time_s : (N,) array_like of float
        Strictly increasing, finite sample times, s. N >= 2.
    values : (N,) or (N, 3) array_like of float
        Finite samples in `unit`; shape (N, 3) holds x, y, z components.

    Notes
    -----
    Both arrays are copied and made read-only, unless they are arrays another
    channel holds (then shared). Channels compare by identity (``eq=False``):
    comparing arrays elementwise has no single truth value.
    """

    name: str
    unit: str
    time_s: np.ndarray
    values: np.ndarray

    def __post_init__(self) -> None:
        name = _checks.label(self.name, "channel name")
        _checks.label(self.unit, f"channel {name!r}: unit")
        t = self.time_s if _held(self.time_s, _HELD_TIMES) else self._checked_time(name)
        v = self.values if _held(self.values, _HELD_VALUES) else self._checked_values(name, t)
        if v.shape[0] != t.size:
            raise HbexuInputError(f"channel {name!r}: values have {v.shape[0]} samples but time_s has {t.size}")
        object.__setattr__(self, "time_s", t)
        object.__setattr__(self, "values", v)

    def _checked_time(self, name: str) -> np.ndarray:
        """A read-only copy of the time axis given, checked (and then held)."""
        t = _as_float_array(self.time_s, f"channel {name!r}: time_s")
        if t.ndim != 1 or t.size < 2:
            raise HbexuInputError(f"channel {name!r}: time_s must be 1-D with at least 2 samples, got shape {t.shape}")
        if not np.all(np.isfinite(t)):
            bad = int(np.flatnonzero(~np.isfinite(t))[0])
            raise HbexuInputError(f"channel {name!r}: time_s[{bad}] = {t[bad]} is not finite")
        steps = np.diff(t)
        if not np.all(steps > 0):
            bad = int(np.flatnonzero(steps <= 0)[0]) + 1
            raise HbexuInputError(
                f"channel {name!r}: time_s must be strictly increasing, but "
                f"time_s[{bad}] = {t[bad]!r} s <= time_s[{bad - 1}] = {t[bad - 1]!r} s"
            )
        t.setflags(write=False)
        _HELD_TIMES[id(t)] = t
        return t

    def _checked_values(self, name: str, t: np.ndarray) -> np.ndarray:
        """A read-only copy of the values given, checked (and then held); ``t``: the checked time axis."""
        v = _as_float_array(self.values, f"channel {name!r}: values")
        if not (v.ndim == 1 or (v.ndim == 2 and v.shape[1] == 3)):
            raise HbexuInputError(f"channel {name!r}: values must have shape (N,) or (N, 3), got {v.shape}")
        if v.shape[0] != t.size:
            raise HbexuInputError(f"channel {name!r}: values have {v.shape[0]} samples but time_s has {t.size}")
        if not np.all(np.isfinite(v)):
            bad = int(np.flatnonzero(~np.all(np.isfinite(v.reshape(t.size, -1)), axis=1))[0])
            raise HbexuInputError(
                f"channel {name!r}: values at sample {bad} (t = {t[bad]!r} s) are not finite: {v[bad]}"
            )
        v.setflags(write=False)
        _HELD_VALUES[id(v)] = v
        return v

    @property
    def n_samples(self) -> int:
        """Number of samples N."""
        return int(self.time_s.size)

    @property
    def n_components(self) -> int:
        """1 for a scalar signal, 3 for x, y, z components."""
        return 1 if self.values.ndim == 1 else 3

    @property
    def duration_s(self) -> float:
        """Time from the first to the last sample, s."""
        return float(self.time_s[-1] - self.time_s[0])

    def is_uniform(self, rtol: float = UNIFORM_RTOL) -> bool:
        """Whether all sample spacings equal the mean spacing within `rtol`."""
        try:
            uniform_sample_interval_s(self.time_s, rtol)
        except ValueError:
            return False
        return True

    @property
    def sample_interval_s(self) -> float:
        """Sampling interval T, s.

        Raises
        ------
        HbexuInputError
            If the channel is not uniformly sampled.
        """
        try:
            return uniform_sample_interval_s(self.time_s)
        except ValueError as error:
            raise HbexuInputError(f"channel {self.name!r}: {error}") from None

    def with_values(self, values: ArrayLike, *, name: str | None = None, unit: str | None = None) -> Channel:
        """Return a new channel on the same time axis with other values.

        Parameters
        ----------
        values : (N,) or (N, 3) array_like of float
            New samples.
        name, unit : str, optional
            New name and unit; by default those of this channel.
        """
        return Channel(
            name=self.name if name is None else name,
            unit=self.unit if unit is None else unit,
            time_s=self.time_s,
            values=values,
        )

    def component(self, axis: int | str) -> Channel:
        """Return one component of a three-component channel.

        Parameters
        ----------
        axis : {0, 1, 2, "x", "y", "z"}
            Component to take.

        Returns
        -------
        Channel
            Scalar channel named ``"<name>_<axis>"``.
        """
        if self.n_components != 3:
            raise HbexuInputError(f"channel {self.name!r} has one component; component() needs (N, 3)")
        index = "xyz".find(axis.lower()) if isinstance(axis, str) and len(axis) == 1 else axis
        if isinstance(index, bool) or index not in (0, 1, 2):
            raise HbexuInputError(f"axis must be one of 0, 1, 2, 'x', 'y', 'z', got {axis!r}")
        label = "xyz"[index]
        return self.with_values(self.values[:, index], name=f"{self.name}_{label}")

    def resultant(self) -> Channel:
        """Return the resultant magnitude sqrt(x^2 + y^2 + z^2) of a three-component channel.

        Filter the components before forming the resultant (SAE J211-1).

        Returns
        -------
        Channel
            Scalar channel named ``"<name>_resultant"``, same unit.
        """
        if self.n_components != 3:
            raise HbexuInputError(f"channel {self.name!r} has one component; resultant() needs (N, 3)")
        return self.with_values(np.linalg.norm(self.values, axis=1), name=f"{self.name}_resultant")


def resample_uniform(
    channel: Channel,
    sample_interval_s: float,
    *,
    start_s: float | None = None,
    end_s: float | None = None,
) -> Channel:
    """Linearly interpolate a channel onto a uniform time grid.

    Parameters
    ----------
    channel : Channel
        Signal to resample; need not be uniformly sampled.
    sample_interval_s : float
        Interval T of the new grid, s; > 0.
    start_s, end_s : float, optional
        First time of the grid and latest allowed time, s, within the channel's
        time range. Default: the channel's first and last sample time.

    Returns
    -------
    Channel
        Same name and unit, times ``start_s + k T`` for k = 0, 1, ... up to
        `end_s` (included when it falls on the grid within 1e-9 T).

    Notes
    -----
    Linear interpolation does not remove content above the new Nyquist
    frequency: resample to a rate well above the CFC you will apply.
    """
    interval_s = _checks.positive_number(sample_interval_s, "sample_interval_s", "s")
    t = channel.time_s
    start = float(t[0]) if start_s is None else _checks.finite_number(start_s, "start_s")
    end = float(t[-1]) if end_s is None else _checks.finite_number(end_s, "end_s")
    # A tolerance of one part in 1e9 of T absorbs rounding in the caller's end time.
    slack = 1e-9 * interval_s
    if not (t[0] - slack <= start < end <= t[-1] + slack):
        raise HbexuInputError(
            f"channel {channel.name!r}: need {t[0]!r} s <= start_s < end_s <= {t[-1]!r} s, "
            f"got start_s = {start!r} s, end_s = {end!r} s"
        )
    count = int(math.floor((end - start) / interval_s + 1e-9)) + 1
    if count < 2:
        raise HbexuInputError(
            f"channel {channel.name!r}: the range {start!r}..{end!r} s holds fewer than 2 samples "
            f"at sample_interval_s = {sample_interval_s!r} s"
        )
    # np.interp holds the end values outside the data, so the slack never extrapolates.
    grid_s = start + interval_s * np.arange(count)
    if channel.n_components == 1:
        values = np.interp(grid_s, t, channel.values)
    else:
        values = np.column_stack([np.interp(grid_s, t, channel.values[:, k]) for k in range(3)])
    return Channel(name=channel.name, unit=channel.unit, time_s=grid_s, values=values)

"""Channel frequency class (CFC) filter of SAE J211-1 Appendix C and ISO 6487 Annex A.

The filter is a 2-pole low-pass Butterworth recursion run forward and then
backward over the result, so the overall response is 4-pole and free of phase
shift. With sampling interval T::

    Y[n] = a0 X[n] + a1 X[n-1] + a2 X[n-2] + b1 Y[n-1] + b2 Y[n-2]
    wd = 2 pi CFC k,   wa = tan(wd T / 2),   D = 1 + sqrt(2) wa + wa^2
    a0 = wa^2 / D,  a1 = 2 a0,  a2 = a0
    b1 = -2 (wa^2 - 1) / D,  b2 = (-1 + sqrt(2) wa - wa^2) / D

k = 2.0775 in SAE J211-1 and 1.25 * 5/3 (about 2.0833) in ISO 6487. The
combined response is -3 dB near 5/3 CFC (the J211 frequency F_N) and within a
fraction of a dB of unity up to CFC (the frequency F_H).
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from numpy.typing import ArrayLike

from hbexu.analysis import _checks
from hbexu.analysis.signals import Channel, uniform_sample_interval_s
from hbexu.errors import HbexuInputError, HbexuWarning

#: Design-frequency factor k of SAE J211-1 Appendix C.
SAE_J211_K = 2.0775
#: Design-frequency factor k of ISO 6487 Annex A, 1.25 * 5/3 = 2.08333...
ISO_6487_K = 1.25 * 5.0 / 3.0
#: The channel frequency classes that SAE J211-1 and ISO 6487 define, Hz.
STANDARD_CFC_CLASSES = (1000, 600, 180, 60)

#: J211-1 asks for a sampling rate of about ten times the CFC (10 kHz for CFC 1000).
_MIN_RATE_PER_CFC = 10.0


class SamplingRateWarning(HbexuWarning):
    """The sampling rate is lower than SAE J211-1 recommends for the chosen CFC."""


@dataclass(frozen=True)
class CfcCoefficients:
    """Coefficients of one pass of the CFC recursion.

    Attributes
    ----------
    cfc : float
        Channel frequency class, Hz.
    sample_interval_s : float
        Sampling interval T, s.
    k : float
        Design-frequency factor (2.0775 SAE J211-1, 2.0833 ISO 6487).
    a0, a1, a2 : float
        Feed-forward coefficients of X[n], X[n-1], X[n-2].
    b1, b2 : float
        Feedback coefficients of Y[n-1], Y[n-2] (J211 sign convention:
        added, not subtracted).
    """

    cfc: float
    sample_interval_s: float
    k: float
    a0: float
    a1: float
    a2: float
    b1: float
    b2: float

    @property
    def design_frequency_hz(self) -> float:
        """Analog design frequency k * CFC of the 2-pole stage, Hz."""
        return self.k * self.cfc

    def as_transfer_function(self) -> tuple[np.ndarray, np.ndarray]:
        """Return ``(b, a)`` in scipy.signal's convention (``a[0] = 1``, feedback negated)."""
        return (
            np.array([self.a0, self.a1, self.a2]),
            np.array([1.0, -self.b1, -self.b2]),
        )


def cfc_coefficients(cfc: float, sample_interval_s: float, *, k: float = SAE_J211_K) -> CfcCoefficients:
    """Compute the coefficients of the J211 / ISO 6487 2-pole Butterworth stage.

    Parameters
    ----------
    cfc : float
        Channel frequency class, Hz; > 0. The standards define 1000, 600, 180
        and 60; any other positive value gives the same construction for
        another cut-off, outside the standards' corridors.
    sample_interval_s : float
        Sampling interval T, s; > 0.
    k : float, optional
        Design-frequency factor: :data:`SAE_J211_K` (default) or
        :data:`ISO_6487_K`.

    Returns
    -------
    CfcCoefficients

    Raises
    ------
    HbexuInputError
        If a value is not positive and finite, or if the design frequency
        k * CFC is not below the Nyquist frequency 1 / (2 T).
    """
    cfc_hz = _checks.positive_number(cfc, "cfc", "Hz")
    interval_s = _checks.positive_number(sample_interval_s, "sample_interval_s", "s")
    factor = _checks.positive_number(k, "k")
    nyquist_hz = 0.5 / interval_s
    if factor * cfc_hz >= nyquist_hz:
        raise HbexuInputError(
            f"CFC {cfc_hz:g} needs a design frequency k*CFC = {factor * cfc_hz:.6g} Hz below the "
            f"Nyquist frequency {nyquist_hz:.6g} Hz of sample_interval_s = {interval_s!r} s; "
            f"sample at least {2 * factor * cfc_hz:.6g} Hz (J211 recommends "
            f"{_MIN_RATE_PER_CFC * cfc_hz:.6g} Hz)"
        )
    wd = 2.0 * math.pi * cfc_hz * factor
    wa = math.tan(wd * interval_s / 2.0)
    denominator = 1.0 + math.sqrt(2.0) * wa + wa**2
    a0 = wa**2 / denominator
    return CfcCoefficients(
        cfc=cfc_hz,
        sample_interval_s=interval_s,
        k=factor,
        a0=a0,
        a1=2.0 * a0,
        a2=a0,
        b1=-2.0 * (wa**2 - 1.0) / denominator,
        b2=(-1.0 + math.sqrt(2.0) * wa - wa**2) / denominator,
    )


def cfc_startup_padlen(sample_interval_s: float) -> int:
    """Return the number of samples reflected at each end: about 10 ms, at least 100.

    Parameters
    ----------
    sample_interval_s : float
        Sampling interval T, s; > 0.

    Returns
    -------
    int
        ``max(100, round(0.01 / T))``.
    """
    interval_s = _checks.positive_number(sample_interval_s, "sample_interval_s", "s")
    return max(100, round(0.01 / interval_s))


#: samples per block of :func:`_second_order_section` (a block costs L^2 products per sample column, the
#: recursion over the blocks log2(N / L) steps)
_BLOCK_SAMPLES = 32


def _second_order_section(b: np.ndarray, a: np.ndarray, x: np.ndarray, state: np.ndarray) -> np.ndarray:
    """``scipy.signal.lfilter(b, a, x, zi=state)[0]`` of a 2-pole section (``a[0] = 1``) for one signal x (N,)
    and its initial state (2,), in numpy (scipy.signal takes 0.6 s to import, more than a simulation's
    filtering).

    Direct form II transposed, as lfilter runs it, is the state space s[n+1] = A s[n] + B x[n],
    y[n] = s[n][0] + b0 x[n] with A = [[-a1, 1], [-a2, 0]] and B = (b1 - a1 b0, b2 - a2 b0). Cut into blocks
    of L samples, a block's output is its zero-state response (the impulse response's Toeplitz matrix times
    its samples) plus the response to its initial state; the initial states follow block to block,
    S[k+1] = A^L S[k] + R[k], a recursion that a prefix scan solves in log2(N / L) vectorised steps. Exact in
    exact arithmetic; in floating point it agrees with lfilter to rounding (tests)."""
    toeplitz, from_state, to_state, across, to_modal = _block_matrices(tuple(float(v) for v in b), float(a[1]),
                                                                      float(a[2]), _BLOCK_SAMPLES)
    block, length = len(toeplitz), len(x)
    count = -(-length // block)
    samples = np.zeros(count * block)
    samples[:length] = x
    samples = samples.reshape(count, block).T  # (L, blocks): block k in column k
    # the state after each block: T[k] = A^L T[k-1] + R[k], T[-1] = the initial state (an inclusive scan)
    start = to_modal @ state
    after = to_state @ samples
    after[:, 0] += across @ start
    step, jump = across, 1
    while jump < count:
        after[:, jump:] += step @ after[:, :-jump]
        step, jump = step @ step, 2 * jump
    before = np.concatenate([start[:, None], after[:, :-1]], axis=1)
    return (toeplitz @ samples + from_state @ before).T.reshape(-1)[:length]


@lru_cache(maxsize=64)
def _block_matrices(b: tuple[float, float, float], a1: float, a2: float,
                    block: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The matrices of :func:`_second_order_section` for blocks of ``block`` samples, in the modal coordinates
    z = V^-1 s of the state: the impulse response's Toeplitz matrix (L, L), the block's initial state's effect
    on each output (L, 2), each input's effect on the block's final state (2, L), the state's own advance over
    a block (2, 2) and V^-1.

    In the direct form's own coordinates A = [[-a1, 1], [-a2, 0]] is far from normal (its powers grow to 30
    for CFC 60 sampled at 100 kHz, and with them the rounding); for complex poles r e^(+-i phi) the modal form
    r [[cos phi, sin phi], [-sin phi, cos phi]] has powers of norm r^j <= 1."""
    system, direct_inflow = _state_space(b, a1, a2)
    values, vectors = np.linalg.eig(system)
    if abs(values[0].imag) > 0:
        vector = vectors[:, int(np.argmax(values.imag))]
        vector = vector * np.exp(-0.5j * np.angle(vector @ vector))  # real and imaginary parts orthogonal
        basis = np.column_stack([vector.real, vector.imag])
    else:  # real poles (not a CFC filter's): the direct form
        basis = np.eye(2)
    to_modal = np.linalg.inv(basis)
    modal = to_modal @ system @ basis
    powers = [np.eye(2)]  # M^0 .. M^L
    for _ in range(block):
        powers.append(modal @ powers[-1])
    inflow = to_modal @ direct_inflow
    output = basis[0]  # y = (V z)[0] + b0 x
    # impulse response h[0] = b0, h[m] = C M^(m-1) B
    impulse = np.concatenate([[b[0]], [output @ powers[m - 1] @ inflow for m in range(1, block)]])
    lag = np.arange(block)[:, None] - np.arange(block)[None, :]
    toeplitz = np.where(lag >= 0, impulse[np.maximum(lag, 0)], 0.0)
    from_state = np.array([output @ powers[j] for j in range(block)])
    to_state = np.stack([powers[block - 1 - i] @ inflow for i in range(block)], axis=1)
    for matrix in (toeplitz, from_state, to_state, powers[block], to_modal):
        matrix.setflags(write=False)
    return toeplitz, from_state, to_state, powers[block], to_modal


def _state_space(b: tuple[float, float, float], a1: float, a2: float) -> tuple[np.ndarray, np.ndarray]:
    """A and B of the section's direct form II transposed, s[n+1] = A s[n] + B x[n] (see
    :func:`_second_order_section`)."""
    b0, b1, b2 = b
    return np.array([[-a1, 1.0], [-a2, 0.0]]), np.array([b1 - a1 * b0, b2 - a2 * b0])


def _steady_state(b: np.ndarray, a: np.ndarray) -> np.ndarray:
    """The state of :func:`_second_order_section` under a constant input of 1 (``scipy.signal.lfilter_zi``):
    s = A s + B."""
    system, inflow = _state_space(tuple(float(v) for v in b), float(a[1]), float(a[2]))
    return np.linalg.solve(np.eye(2) - system, inflow)


def _point_reflect(x: np.ndarray, padlen: int) -> np.ndarray:
    """Extend x (along axis 0) by `padlen` samples mirrored through each end point."""
    head = 2.0 * x[0] - x[padlen:0:-1]
    tail = 2.0 * x[-1] - x[-2 : -padlen - 2 : -1]
    return np.concatenate([head, x, tail], axis=0)


def cfc_filter_values(
    values: ArrayLike,
    sample_interval_s: float,
    cfc: float,
    *,
    k: float = SAE_J211_K,
    padlen: int | None = None,
) -> np.ndarray:
    """Filter uniformly sampled values with the 4-pole phaseless CFC filter.

    Parameters
    ----------
    values : (N,) or (N, M) array_like of float
        Samples, any unit; columns are filtered independently.
    sample_interval_s : float
        Sampling interval T, s.
    cfc : float
        Channel frequency class, Hz (see :func:`cfc_coefficients`).
    k : float, optional
        Design-frequency factor, :data:`SAE_J211_K` (default) or :data:`ISO_6487_K`.
    padlen : int, optional
        Samples point-reflected at each end before filtering. Default
        :func:`cfc_startup_padlen` (about 10 ms, at least 100), limited to
        N - 1 for short records.

    Returns
    -------
    (N,) or (N, M) numpy.ndarray of float
        Filtered values, same unit; a new array.

    Notes
    -----
    Start-up: the record is extended at both ends by point reflection
    (``2 x[0] - x[i]``), each pass starts from the steady state of its first
    sample, and the extension is cut off afterwards. This is what
    ``scipy.signal.filtfilt(b, a, x, padtype="odd", padlen=padlen)`` does.
    A constant signal passes unchanged.
    """
    x = np.array(values, dtype=float)
    if x.ndim not in (1, 2) or x.shape[0] < 2:
        raise HbexuInputError(f"values must have shape (N,) or (N, M) with N >= 2, got {x.shape}")
    if not np.all(np.isfinite(x)):
        raise HbexuInputError("values must be finite")
    coefficients = cfc_coefficients(cfc, sample_interval_s, k=k)
    if padlen is None:
        pad = min(cfc_startup_padlen(sample_interval_s), x.shape[0] - 1)
    else:
        if isinstance(padlen, bool) or not isinstance(padlen, (int, np.integer)):
            raise HbexuInputError(f"padlen must be an integer number of samples, got {padlen!r}")
        pad = int(padlen)
        if not 0 <= pad < x.shape[0]:
            raise HbexuInputError(f"padlen must be in 0..{x.shape[0] - 1} samples, got {padlen!r}")
    rate_hz = 1.0 / coefficients.sample_interval_s
    if rate_hz < _MIN_RATE_PER_CFC * coefficients.cfc * (1.0 - 1e-9):
        warnings.warn(
            f"sampling rate {rate_hz:.6g} Hz is below the {_MIN_RATE_PER_CFC:g} x CFC = "
            f"{_MIN_RATE_PER_CFC * coefficients.cfc:.6g} Hz that SAE J211-1 recommends for "
            f"CFC {coefficients.cfc:g}",
            SamplingRateWarning,
            stacklevel=2,
        )

    b, a = coefficients.as_transfer_function()
    zi = _steady_state(b, a)
    padded = _point_reflect(x, pad) if pad > 0 else x
    columns = padded.reshape(padded.shape[0], -1)
    filtered = np.empty_like(columns)
    for j in range(columns.shape[1]):  # column by column: a component's result does not depend on the others
        forward = _second_order_section(b, a, columns[:, j], zi * columns[0, j])
        filtered[:, j] = _second_order_section(b, a, forward[::-1], zi * forward[-1])[::-1]
    return np.ascontiguousarray(filtered.reshape(padded.shape)[pad : pad + x.shape[0]])


def cfc_filter(channel: Channel, cfc: float, *, k: float = SAE_J211_K) -> Channel:
    """Filter a channel with the CFC filter, component by component.

    Parameters
    ----------
    channel : Channel
        Uniformly sampled signal, shape (N,) or (N, 3).
    cfc : float
        Channel frequency class, Hz: 1000 (head, neck force, pelvis), 600 (neck
        moment, femur, lower leg), 180 (thorax), 60 (vehicle structure).
    k : float, optional
        Design-frequency factor, :data:`SAE_J211_K` (default) or :data:`ISO_6487_K`.

    Returns
    -------
    Channel
        Filtered channel with the same name, unit and time axis. Form
        resultants from the filtered components (``.resultant()``), not the
        other way round.

    Raises
    ------
    HbexuInputError
        If the channel is not uniformly sampled or the sampling rate is too
        low for the class.
    """
    try:
        interval_s = uniform_sample_interval_s(channel.time_s)
    except ValueError as error:
        raise HbexuInputError(f"channel {channel.name!r}: cannot CFC-filter: {error}") from None
    filtered = cfc_filter_values(channel.values, interval_s, cfc, k=k)
    return channel.with_values(filtered)

"""Time zero (T0) of an impact: first vehicle contact, the time origin SAE J211 gives a test.

T0 is the first channel sample at which the resultant contact force between the body and the vehicle reaches
:data:`CONTACT_THRESHOLD_N`, so that a sample lies exactly at T0. Every channel and pose time axis, and every
event time in ``results.json``, runs from T0 (negative before contact; the simulation starts at ``-T0``). A run
in which the van never touches the body keeps the start of the simulation as its time zero, and says so.

The experiment's time origin is not stated; the fitted initial gap (:mod:`hbexu.scenarios.calibration`) places
it at the start of the simulation. Its time from T0 is ``experiment_time_origin_s``; a time ``t`` from T0 is
``t - experiment_time_origin_s`` on the experiment's clock.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Mapping

import numpy as np

from hbexu.analysis import Channel

#: a body-vehicle contact force at or above this is contact, N
CONTACT_THRESHOLD_N = 50.0
DEFINITION = (f"first vehicle contact (SAE J211 time zero): the first channel sample at which the resultant "
              f"contact force between the body and the van is at least {CONTACT_THRESHOLD_N:g} N")
NO_CONTACT = "the start of the simulation: the van does not touch the body within the run"
#: the poses' sample rate, Hz
POSE_RATE_HZ = 1000.0


@dataclass(frozen=True)
class TimeZero:
    """Time zero of a run.

    Attributes
    ----------
    simulation_time_s : float
        T0 on the simulation clock (s after the start of the impact run).
    index : int
        The channel sample at T0.
    contact : bool
        Whether T0 is first vehicle contact (else the start of the simulation).
    """

    simulation_time_s: float
    index: int
    contact: bool

    def document(self, time_s: np.ndarray) -> dict[str, Any]:
        """The ``time_zero`` entry of ``results.json`` for channels on ``time_s`` (from T0)."""
        return {"definition": DEFINITION if self.contact else NO_CONTACT,
                "threshold_N": CONTACT_THRESHOLD_N, "simulation_time_s": self.simulation_time_s,
                "simulation_start_time_s": float(time_s[0]) if len(time_s) else -self.simulation_time_s,
                "simulation_end_time_s": float(time_s[-1]) if len(time_s) else -self.simulation_time_s}


def find_time_zero(time_s: np.ndarray, vehicle_force_N: np.ndarray) -> TimeZero:
    """T0 of channels on the simulation clock ``time_s`` (n,) from the body-vehicle contact force (n, 3), N."""
    touching = np.flatnonzero(np.linalg.norm(vehicle_force_N, axis=1) >= CONTACT_THRESHOLD_N)
    if not len(touching) or not len(time_s):
        return TimeZero(float(time_s[0]) if len(time_s) else 0.0, 0, False)
    return TimeZero(float(time_s[touching[0]]), int(touching[0]), True)


def from_time_zero(channels: Mapping[str, Channel], zero: TimeZero) -> dict[str, Channel]:
    """The channels on a time axis from T0 (exactly 0 at the T0 sample)."""
    shifted: dict[str, Channel] = {}
    axes: dict[int, np.ndarray] = {}  # each time axis shifted once; the channels on it share the result
    for name, channel in channels.items():
        time_s = axes.get(id(channel.time_s))
        shifted[name] = Channel(channel.name, channel.unit, channel.time_s - zero.simulation_time_s
                                if time_s is None else time_s, channel.values)
        axes[id(channel.time_s)] = shifted[name].time_s
    return shifted


def pose_indices(count: int, zero: TimeZero, sample_interval_s: float) -> np.ndarray:
    """The channel samples (``sample_interval_s`` apart) kept as poses: every 1 / :data:`POSE_RATE_HZ` counted
    from T0, and the first and the last sample (so that the start, T0 and the end are shown exactly)."""
    stride = max(1, int(round(1.0 / (POSE_RATE_HZ * sample_interval_s))))
    return np.unique(np.concatenate([[0], np.arange(zero.index % stride, count, stride), [count - 1]])) if count \
        else np.zeros(0, dtype=int)

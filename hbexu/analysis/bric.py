"""BrIC, the brain injury criterion (Takhounts et al. 2013).

BrIC = sqrt((wx / wxC)^2 + (wy / wyC)^2 + (wz / wzC)^2) with w the peak magnitude of the head angular
velocity about each axis of the head's anatomical (SAE J211) frame and wC the critical values
(``injury_criteria.toml``, ``bric.critical_rad_per_s``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from hbexu.analysis.injury_data import criteria_entry
from hbexu.analysis.signals import Channel
from hbexu.errors import HbexuInputError


def bric_critical_values(name: str = "average_csdm_mps") -> tuple[float, float, float]:
    """The critical angular velocities about x, y, z (rad/s) of the set ``bric.critical_rad_per_s.<name>``."""
    entry = criteria_entry(f"bric.critical_rad_per_s.{name}")
    return float(entry["wx"]), float(entry["wy"]), float(entry["wz"])


@dataclass(frozen=True)
class BricResult:
    """BrIC and its inputs: the peak magnitudes (rad/s) about x, y, z and the critical values used."""

    value: float
    peaks_rad_s: tuple[float, float, float]
    critical_rad_s: tuple[float, float, float]


def bric(angular_velocity: Channel, critical_rad_s: tuple[float, float, float] | None = None) -> BricResult:
    """BrIC of a head angular velocity channel (N, 3), rad/s, in the head's J211 frame (already filtered)."""
    if angular_velocity.n_components != 3 or angular_velocity.unit != "rad/s":
        raise HbexuInputError(f"BrIC needs the three head angular velocity components in rad/s, got "
                              f"{angular_velocity.name!r} in {angular_velocity.unit!r} with shape "
                              f"{angular_velocity.values.shape}")
    critical = critical_rad_s or bric_critical_values()
    if len(critical) != 3 or not all(np.isfinite(c) and c > 0 for c in critical):
        raise HbexuInputError(f"BrIC critical angular velocities must be three values > 0 rad/s, got {critical!r}")
    peaks = np.max(np.abs(angular_velocity.values), axis=0)
    value = float(np.sqrt(np.sum((peaks / np.asarray(critical, dtype=float)) ** 2)))
    return BricResult(value, tuple(float(p) for p in peaks), tuple(float(c) for c in critical))

"""Nij, the normalised neck injury criterion (FMVSS 208 S6.6; Eppinger et al. 2000).

At every sample, Nij = |Fz| / Fzc + |My| / Myc with the intercepts of the load case present: tension
(Fz >= 0) or compression, flexion (My >= 0) or extension; the four cases' peaks (Ntf, Nte, Ncf, Nce) and their
maximum are reported. Fz and My are the upper-neck axial force and the moment about the occipital condyles in
SAE J211 signs (tension and flexion positive), filtered at CFC 600 by the caller (FMVSS 208).

The intercepts are published for the Hybrid III sizes (``injury_criteria.toml``); for another body size they
are scaled as Mertz et al. (2003) scale injury assessment values: forces by lambda^2, moments by lambda^3,
lambda the ratio of a characteristic length (the neck circumference) to the reference's.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from hbexu.analysis import _checks
from hbexu.analysis.injury_data import criteria_entry
from hbexu.analysis.signals import Channel
from hbexu.errors import HbexuInputError

#: the four load cases: (name, tension, flexion)
LOAD_CASES = (("tension_flexion", True, True), ("tension_extension", True, False),
              ("compression_flexion", False, True), ("compression_extension", False, False))


@dataclass(frozen=True)
class NijIntercepts:
    """Critical intercepts: tension and compression force (N), flexion and extension moment (N m), all > 0."""

    tension_N: float
    compression_N: float
    flexion_Nm: float
    extension_Nm: float

    def __post_init__(self) -> None:
        for name in ("tension_N", "compression_N", "flexion_Nm", "extension_Nm"):
            _checks.positive_number(getattr(self, name), f"Nij intercept {name}", "N" if name.endswith("N") else "N m")

    def scaled(self, length_ratio: float, force_exponent: float = 2.0, moment_exponent: float = 3.0) -> "NijIntercepts":
        """The intercepts of a body ``length_ratio`` times the reference's size (Mertz scaling)."""
        ratio = _checks.positive_number(length_ratio, "Nij length_ratio")
        force, moment = ratio**force_exponent, ratio**moment_exponent
        return NijIntercepts(self.tension_N * force, self.compression_N * force, self.flexion_Nm * moment,
                             self.extension_Nm * moment)

    def document(self) -> dict[str, float]:
        """JSON-ready values."""
        return {"tension_N": self.tension_N, "compression_N": self.compression_N, "flexion_Nm": self.flexion_Nm,
                "extension_Nm": self.extension_Nm}


def nij_intercepts(name: str = "hybrid3_50th_male_in_position", length_ratio: float = 1.0) -> NijIntercepts:
    """The published intercepts ``nij.intercepts.<name>``, scaled by ``length_ratio`` with the exponents of
    ``nij.scaling``."""
    entry = criteria_entry(f"nij.intercepts.{name}")
    scaling = criteria_entry("nij.scaling")
    published = NijIntercepts(entry["tension_N"], entry["compression_N"], entry["flexion_Nm"], entry["extension_Nm"])
    return published.scaled(length_ratio, scaling["force_exponent"], scaling["moment_exponent"])


@dataclass(frozen=True)
class NijResult:
    """Peak Nij of each load case, their maximum, its load case and time (s)."""

    tension_flexion: float
    tension_extension: float
    compression_flexion: float
    compression_extension: float
    maximum: float
    load_case: str
    time_s: float


def nij(axial_force: Channel, flexion_moment: Channel, intercepts: NijIntercepts) -> NijResult:
    """Nij of an upper-neck axial force (N, tension > 0) and moment (N m, flexion > 0) on one time axis.

    Both are scalar channels, already filtered (CFC 600 for FMVSS 208)."""
    for channel, unit in ((axial_force, "N"), (flexion_moment, "N m")):
        if channel.n_components != 1 or channel.unit.replace("*", " ").replace("Nm", "N m") != unit:
            raise HbexuInputError(f"Nij needs a scalar channel in {unit}, got {channel.name!r} in {channel.unit!r} "
                                  f"with shape {channel.values.shape}")
    if not np.array_equal(axial_force.time_s, flexion_moment.time_s):
        raise HbexuInputError(f"Nij needs force and moment on one time axis: {axial_force.name!r} and "
                              f"{flexion_moment.name!r} differ")
    fz, my = axial_force.values, flexion_moment.values
    tension, flexion = fz >= 0.0, my >= 0.0
    value = np.abs(fz) / np.where(tension, intercepts.tension_N, intercepts.compression_N) + \
        np.abs(my) / np.where(flexion, intercepts.flexion_Nm, intercepts.extension_Nm)
    peaks = {name: float(np.max(value, where=(tension == t) & (flexion == f), initial=0.0))
             for name, t, f in LOAD_CASES}
    index = int(np.argmax(value))
    case = next(name for name, t, f in LOAD_CASES if tension[index] == t and flexion[index] == f)
    return NijResult(**peaks, maximum=float(value[index]), load_case=case, time_s=float(axial_force.time_s[index]))

"""Contact spheres of the segments, derived from the subject's (scaled) GEBOD contact ellipsoids: part of
the model (the contact pairs of :mod:`hbexu.contact` and the scenarios use them; :mod:`hbexu.geometry` only
draws them).

The shipped table ``hbexu/data/contact_spheres.csv`` places a few spheres per side-free segment in units of
the segment's contact ellipsoid (see its header for the derivation), so the spheres follow the subject's
anthropometry: 32 rows, 1-5 spheres per segment, the limb rows serving left and right, so 52 spheres on the
15 segments, for Exudyn's pair contacts against vehicle meshes, the road and each other.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import lru_cache
from types import MappingProxyType
from typing import Mapping

import numpy as np
from numpy.typing import ArrayLike, NDArray

from hbexu.bodies.segments import SEGMENT_NAMES, SIDE_FREE_SEGMENT_NAMES, lateral_sign, side_free_name
from hbexu.data import parse_float, read_table, table_rows
from hbexu.errors import HbexuInputError
from hbexu.subject import Subject

CONTACT_FILE = "contact_spheres.csv"
CONTACT_COLUMNS = {"segment", "region", "centre_x", "centre_lateral", "centre_z", "radius", "radius_axis"}
REGIONS = ("head", "neck", "thorax", "abdomen", "pelvis", "upper_leg", "lower_leg", "foot", "upper_arm",
           "lower_arm")
AXIS_INDEX = {"x": 0, "y": 1, "z": 2}


@dataclass(frozen=True)
class ContactSphere:
    """One contact sphere fixed to a segment.

    Attributes
    ----------
    segment : str
        Segment the sphere belongs to, one of :data:`hbexu.SEGMENT_NAMES`.
    centre_m : (3,) float
        Sphere centre in the segment frame (origin at the CG), m; read-only.
    radius_m : float
        Sphere radius, m; > 0.
    region : str
        Body region of its contact characteristic, one of :data:`REGIONS`.
    """

    segment: str
    centre_m: NDArray[np.float64] = field(repr=False)
    radius_m: float
    region: str

    def __post_init__(self) -> None:
        if self.segment not in SEGMENT_NAMES:
            raise HbexuInputError(f"unknown segment {self.segment!r}; allowed: {list(SEGMENT_NAMES)}")
        centre = np.array(self.centre_m, dtype=float).reshape(3)
        if not np.all(np.isfinite(centre)):
            raise HbexuInputError(f"segment {self.segment!r}: contact sphere centre must be finite, "
                                  f"got {centre.tolist()}")
        centre.setflags(write=False)
        object.__setattr__(self, "centre_m", centre)
        if not (np.isfinite(self.radius_m) and self.radius_m > 0.0):
            raise HbexuInputError(f"segment {self.segment!r}: contact sphere radius must be > 0 m, got {self.radius_m}")
        object.__setattr__(self, "radius_m", float(self.radius_m))
        if self.region not in REGIONS:
            raise HbexuInputError(f"segment {self.segment!r}: unknown contact region {self.region!r}; "
                                  f"allowed: {list(REGIONS)}")

    def global_centre_m(self, position_m: ArrayLike, rotation: ArrayLike) -> NDArray[np.float64]:
        """Sphere centre in the global frame for a segment pose (CG position, m; rotation matrix), m."""
        return np.asarray(position_m, dtype=float) + np.asarray(rotation, dtype=float) @ self.centre_m


@dataclass(frozen=True)
class SphereRow:
    """One validated row of the contact-sphere table (dimensionless, ellipsoid units)."""

    shape: str
    region: str
    centre: tuple[float, float, float]
    radius: float
    radius_axis: str


def sphere_rows(rows: list[Mapping[str, str]], source: str = CONTACT_FILE) -> tuple[SphereRow, ...]:
    """Validate the rows of a contact-sphere table."""
    result = []
    for label, _, row in table_rows(rows, CONTACT_COLUMNS, source, "segment", SIDE_FREE_SEGMENT_NAMES):
        if row["region"] not in REGIONS:
            raise HbexuInputError(f"{source}: {label}: unknown region {row['region']!r}; allowed: {list(REGIONS)}")
        if row["radius_axis"] not in AXIS_INDEX:
            raise HbexuInputError(f"{source}: {label}: radius_axis must be one of {list(AXIS_INDEX)}, "
                                  f"got {row['radius_axis']!r}")
        centre = tuple(parse_float(row[k], source, f"{label} {k}") for k in ("centre_x", "centre_lateral", "centre_z"))
        result.append(SphereRow(row["segment"], row["region"], centre,  # type: ignore[arg-type]
                                parse_float(row["radius"], source, f"{label} radius", positive=True),
                                row["radius_axis"]))
    missing = [n for n in SIDE_FREE_SEGMENT_NAMES if n not in {r.shape for r in result}]
    if missing:
        raise HbexuInputError(f"{source}: no contact spheres for segment(s) {missing}")
    return tuple(result)


def spheres_for_segment(subject: Subject, segment: str, rows: tuple[SphereRow, ...]) -> tuple[ContactSphere, ...]:
    """The contact spheres of one segment of ``subject`` from validated table rows."""
    params = subject.segment(segment)
    semi, centre = params.ellipsoid_semi_axes_m, params.ellipsoid_centre_m
    side = lateral_sign(segment)
    spheres = []
    for row in rows:
        if row.shape != side_free_name(segment):
            continue
        x, lateral, z = row.centre
        y = lateral * side if side != 0.0 else lateral
        spheres.append(ContactSphere(segment=segment, centre_m=centre + semi * np.array([x, y, z]),
                                     radius_m=row.radius * float(semi[AXIS_INDEX[row.radius_axis]]),
                                     region=row.region))
    return tuple(spheres)


@lru_cache(maxsize=1)
def _shipped_rows() -> tuple[SphereRow, ...]:
    """The validated rows of the shipped sphere table (read once: a run asks for the spheres four times)."""
    return sphere_rows(read_table(CONTACT_FILE))


def contact_spheres(subject: Subject) -> Mapping[str, tuple[ContactSphere, ...]]:
    """The contact spheres of all 15 segments of ``subject``, by segment name (segment frames, m)."""
    rows = _shipped_rows()
    return MappingProxyType({name: spheres_for_segment(subject, name, rows) for name in SEGMENT_NAMES})

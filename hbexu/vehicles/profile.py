"""A vehicle front as data: side profile, width, and per zone a force-penetration curve.

Vehicle frame: origin on the road below the foremost bumper point, x forward (direction of travel), y to the
left, z up, m. The profile's corner points run from the lowest front point over the front to the roof; each
starts the zone named beside it; the roof runs back to ``length_m`` and the structure is closed behind
(floor, back). The shape is extruded over the width. A zone's contact characteristic is a loading curve
(:class:`hbexu.contact.laws.LoadingCurve`): a file gives it as ``curve = "penetration_mm:force_kN, ..."`` or,
for a linear zone, as ``stiffness_N_per_m``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Mapping

import numpy as np
from numpy.typing import NDArray

from hbexu.contact.laws import LoadingCurve, linear_curve
from hbexu.errors import HbexuInputError

#: the faces that close the modelled structure behind the front (floor, back, sides)
CLOSING_REGION = "body"
#: a moved zone start keeps at least this height from the profile points before and after it, m
ZONE_START_CLEARANCE_M = 0.05
#: penetration at which a zone's secant stiffness is quoted (the format of the vehicle files), m
SECANT_PENETRATION_M = 0.05
#: the leading edge is the top of the steep front: the first profile point from which the next face is
#: inclined less than this from the horizontal, deg, and at least this long, m (engineering choice: a bonnet
#: is inclined 5-20 deg and 0.5-1.1 m long, a van's front panel and windscreen 65-90 deg; the step behind a
#: bumper is a few cm)
BONNET_ANGLE_DEG = 45.0
MIN_BONNET_LENGTH_M = 0.2


@dataclass(frozen=True)
class VehicleZone:
    """One zone of a front: its loading curve and where the numbers come from."""

    name: str
    curve: LoadingCurve
    source: str = ""

    @property
    def secant_stiffness_N_per_m(self) -> float:
        """Force over penetration at 50 mm (the zone's stiffness for linear estimates), N/m."""
        return float(self.curve.force_at(SECANT_PENETRATION_M) / SECANT_PENETRATION_M)


@dataclass(frozen=True)
class VehicleGeometry:
    """A vehicle front.

    Attributes
    ----------
    name : str
        Catalogue name (``"flat_front_van"``, ``"family_car"``, ...) or the file it was read from.
    kind : str
        What it represents (``"flat_front_van"``, ``"generic_family_car"``, ...).
    profile_m : (n, 2) float
        Corner points (x, z) from the lowest front point over the front to the roof, vehicle frame, m.
    point_regions : tuple of str
        Zone that starts at each profile point.
    width_m, length_m, corner_radius_m : float
        Overall width, depth of the modelled structure behind the front, corner rounding of the mesh, m.
    zones : Mapping[str, VehicleZone]
        Contact characteristic of each zone.
    friction_pedestrian_vehicle : float or None
        Friction of the body on this front, when the file gives one.
    source : str
        The file's provenance (its header's ``source``), and whether its numbers were read in a source
        (``verified``).
    verified : bool
    """

    name: str
    kind: str
    profile_m: NDArray[np.float64] = field(repr=False)
    point_regions: tuple[str, ...]
    width_m: float
    length_m: float
    corner_radius_m: float
    zones: Mapping[str, VehicleZone] = field(repr=False)
    friction_pedestrian_vehicle: float | None = None
    source: str = ""
    verified: bool = False

    def __post_init__(self) -> None:
        profile = np.array(self.profile_m, dtype=float)
        if profile.ndim != 2 or profile.shape[1] != 2 or len(profile) < 3 or not np.all(np.isfinite(profile)):
            raise HbexuInputError(f"vehicle {self.name!r}: the profile must be at least 3 finite (x, z) points, "
                                  f"got shape {profile.shape}")
        if np.any(np.diff(profile[:, 1]) <= 0):
            raise HbexuInputError(f"vehicle {self.name!r}: profile heights must rise from point to point, got "
                                  f"{profile[:, 1].tolist()}")
        if len(self.point_regions) != len(profile):
            raise HbexuInputError(f"vehicle {self.name!r}: one zone per profile point needed")
        unknown = sorted(set(self.point_regions) - set(self.zones))
        if unknown:
            raise HbexuInputError(f"vehicle {self.name!r}: zone(s) {unknown} have no characteristic; known: "
                                  f"{sorted(self.zones)}")
        for label in ("width_m", "length_m"):
            if not getattr(self, label) > 0:
                raise HbexuInputError(f"vehicle {self.name!r}: {label} must be > 0 m, got {getattr(self, label)}")
        if not 0 <= self.corner_radius_m < 0.5 * np.min(np.linalg.norm(np.diff(profile, axis=0), axis=1)):
            raise HbexuInputError(f"vehicle {self.name!r}: corner_radius_m must be >= 0 and below half the "
                                  f"shortest profile edge, got {self.corner_radius_m}")
        if self.friction_pedestrian_vehicle is not None and not 0 <= self.friction_pedestrian_vehicle <= 1.5:
            raise HbexuInputError(f"vehicle {self.name!r}: friction_pedestrian_vehicle must be in [0, 1.5], got "
                                  f"{self.friction_pedestrian_vehicle}")
        profile.setflags(write=False)
        object.__setattr__(self, "profile_m", profile)

    def front_x_m(self, z_m: float) -> float:
        """x of the front surface at height ``z_m`` (unrounded profile), vehicle frame, m."""
        x, z = self.profile_m[:, 0], self.profile_m[:, 1]
        if not z[0] <= z_m <= z[-1]:
            raise HbexuInputError(f"height {z_m} m is outside the front of {self.name!r} [{z[0]}, {z[-1]}] m")
        return float(np.interp(z_m, z, x))

    def outline_m(self) -> NDArray[np.float64]:
        """The front profile with the roof's end point (``length_m`` behind the first point), (n + 1, 2)."""
        front = self.profile_m
        return np.vstack([front, [[front[0, 0] - self.length_m, front[-1, 1]]]])

    def wrap_around_distance_m(self, z_m: float) -> float:
        """Length along the profile from the ground below the lowest front point to the profile point at
        height ``z_m`` (GTR 9 / Euro NCAP WAD, in the vertical longitudinal plane), m."""
        points = self.outline_m()[:-1]
        lengths = np.linalg.norm(np.diff(points, axis=0), axis=1)
        i = int(np.clip(np.searchsorted(points[:, 1], z_m) - 1, 0, len(points) - 2))
        t = (z_m - points[i, 1]) / (points[i + 1, 1] - points[i, 1])
        return float(points[0, 1] + lengths[:i].sum() + t * lengths[i])

    def leading_edge_height_m(self) -> float:
        """Height of the front's leading edge (see :data:`BONNET_ANGLE_DEG`; a van's steep front ends at the
        roof), m: a front higher than a pedestrian's CG projects the body forward (Ravani et al. 1981)."""
        points = self.outline_m()
        for start, end in zip(points[:-1], points[1:]):
            dx, dz = end - start
            if math.degrees(math.atan2(dz, abs(dx))) < BONNET_ANGLE_DEG and math.hypot(dx, dz) >= MIN_BONNET_LENGTH_M:
                return float(start[1])
        return float(points[-1, 1])

    def zone_angle_deg(self, zone: str) -> float:
        """Angle of a zone's first face from the horizontal (a windscreen's or a bonnet's rake), deg."""
        if zone not in self.point_regions:
            raise HbexuInputError(f"vehicle {self.name!r} has no zone {zone!r}; zones: {list(self.point_regions)}")
        points = self.outline_m()
        i = self.point_regions.index(zone)
        dx, dz = points[i + 1] - points[i]
        return float(math.degrees(math.atan2(dz, abs(dx))))

    def with_changes(self, stiffness_N_per_m: Mapping[str, float] | None = None,
                     zone_starts_m: Mapping[str, float] | None = None) -> "VehicleGeometry":
        """The same front with zones made linear at a given stiffness (N/m) and zone starts moved to another
        height (m) along the profile between the points before and after them."""
        from dataclasses import replace

        zones = dict(self.zones)
        for region, value in (stiffness_N_per_m or {}).items():
            if region not in zones:
                raise HbexuInputError(f"unknown zone {region!r} of {self.name!r}; allowed: {sorted(zones)}")
            zones[region] = VehicleZone(region, linear_curve(region, float(value)), "configured")
        profile = np.array(self.profile_m)
        for region, height in (zone_starts_m or {}).items():
            i, low, high = self.zone_start_range(region)
            if height == profile[i, 1]:
                continue  # as given
            if not low <= height <= high:
                raise HbexuInputError(f"zone {region!r} of {self.name!r} must start between {low:g} and {high:g} m "
                                      f"high, got {height!r}")
            before, after = profile[i - 1], profile[i + 1]
            profile[i] = before + (after - before) * (height - before[1]) / (after[1] - before[1])
        return replace(self, profile_m=profile, zones=zones)

    def zone_start_range(self, region: str) -> tuple[int, float, float]:
        """Index of the profile point that starts ``region`` and the heights between which it may move."""
        regions = self.point_regions
        starts = [i for i, name in enumerate(regions) if name == region and (i == 0 or regions[i - 1] != region)]
        if len(starts) != 1 or starts[0] in (0, len(regions) - 1):
            raise HbexuInputError(f"zone {region!r} of {self.name!r} has no single interior start point to move")
        i = starts[0]
        z = self.profile_m[:, 1]
        return i, float(z[i - 1] + ZONE_START_CLEARANCE_M), float(z[i + 1] - ZONE_START_CLEARANCE_M)


def parse_curve(text: str, label: str) -> LoadingCurve:
    """A zone's ``"penetration_mm:force_kN, ..."`` as a loading curve. The origin may be given; where the force
    falls (a windscreen's glass breaking), the loading envelope is kept: pair contacts are elastic and cannot
    follow a fracture, so the curve stays at its highest force until the data rise above it."""
    try:
        pairs = [tuple(float(v) for v in item.split(":")) for item in text.replace(",", " ").split()]
    except ValueError:
        raise HbexuInputError(f"{label}: curve must be 'penetration_mm:force_kN' pairs, got {text!r}") from None
    if not pairs or any(len(p) != 2 or not all(math.isfinite(v) and v >= 0 for v in p) for p in pairs):
        raise HbexuInputError(f"{label}: curve must be pairs of finite numbers >= 0, got {text!r}")
    points = [(d, f) for d, f in pairs if d > 0]
    envelope: list[tuple[float, float]] = []
    for d, f in points:
        if envelope and d <= envelope[-1][0]:
            raise HbexuInputError(f"{label}: curve penetrations must increase, got {text!r}")
        if not envelope or f > envelope[-1][1]:
            envelope.append((d, f))
    if not envelope or envelope[0][1] <= 0:
        raise HbexuInputError(f"{label}: curve needs a point with force > 0, got {text!r}")
    return LoadingCurve(label, np.array([d for d, _ in envelope]) * 1e-3, np.array([f for _, f in envelope]) * 1e3)


def vehicle_from_mapping(data: Mapping[str, Any], name: str, kind: str | None = None) -> VehicleGeometry:
    """A vehicle from the parsed TOML of a vehicle file (the format of ``hbexu/data/vehicles/README.md``)."""
    known = {"vehicle_type", "euro_ncap_gv_counterpart", "euro_ncap_gv_numbers_found", "verified", "width_m",
             "length_m", "corner_radius_m", "friction_pedestrian_vehicle", "friction_source", "profile", "regions",
             "source"}
    unknown = sorted(set(data) - known)
    if unknown:
        raise HbexuInputError(f"vehicle {name!r}: unknown key(s) {unknown}; allowed: {sorted(known)}")
    for key in ("width_m", "length_m", "corner_radius_m", "profile", "regions"):
        if key not in data:
            raise HbexuInputError(f"vehicle {name!r}: missing {key!r}")
    zones = {}
    for region, values in data["regions"].items():
        label = f"vehicle {name!r}, zone {region!r}"
        if not isinstance(values, Mapping):
            raise HbexuInputError(f"{label}: must be a table")
        if "curve" in values:
            curve = parse_curve(str(values["curve"]), region)
        elif isinstance(values.get("stiffness_N_per_m"), (int, float)) and values["stiffness_N_per_m"] > 0:
            curve = linear_curve(region, float(values["stiffness_N_per_m"]))
        else:
            raise HbexuInputError(f"{label}: needs a curve or a stiffness_N_per_m > 0")
        zones[region] = VehicleZone(region, curve, str(values.get("source", "")))
    try:
        profile = np.array([[p["x_m"], p["z_m"]] for p in data["profile"]], dtype=float)
        regions = tuple(str(p["region"]) for p in data["profile"])
    except (KeyError, TypeError, ValueError):
        raise HbexuInputError(f"vehicle {name!r}: every [[profile]] point needs region, x_m and z_m") from None
    friction = data.get("friction_pedestrian_vehicle")
    return VehicleGeometry(name=name, kind=str(data.get("vehicle_type", kind or name)), profile_m=profile,
                           point_regions=regions, width_m=float(data["width_m"]), length_m=float(data["length_m"]),
                           corner_radius_m=float(data["corner_radius_m"]), zones=zones,
                           friction_pedestrian_vehicle=None if friction is None else float(friction),
                           source=str(data.get("source", "")), verified=bool(data.get("verified", False)))

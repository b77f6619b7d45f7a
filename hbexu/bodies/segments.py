"""The 15 body segments: mass, inertia about the CG and contact ellipsoid, in the hbexu frame.

hbexu segment frame: origin at the segment centre of gravity (CG); in the standing posture every
segment frame is parallel to the global frame with x forward, y to the subject's left, z up.
The GEBOD tables use the ATB frame (x forward, y right, z down), i.e. the hbexu frame rotated
180 deg about x; the deck's foot frame is in addition pitched +90 deg (z to the toes, x up).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Iterable, Mapping

import numpy as np
from numpy.typing import NDArray

from hbexu.bodies.inertia import check_inertia, inertia_from_principal
from hbexu.data import parse_float, read_table, table_rows
from hbexu.errors import HbexuInputError
from hbexu.rotations import rot_y, yaw_pitch_roll

SEGMENT_NAMES: tuple[str, ...] = (
    "pelvis", "abdomen", "thorax", "neck", "head",
    "right_upper_leg", "right_lower_leg", "right_foot",
    "left_upper_leg", "left_lower_leg", "left_foot",
    "right_upper_arm", "right_lower_arm",
    "left_upper_arm", "left_lower_arm",
)
#: prefixes of the paired segments and joints
SIDE_PREFIXES = ("right_", "left_")


def side_free_name(name: str) -> str:
    """A segment or joint name without its side: ``right_upper_leg`` -> ``upper_leg``, ``neck`` -> ``neck``."""
    for side in SIDE_PREFIXES:
        if name.startswith(side):
            return name[len(side):]
    return name


#: the segment names without their side, in the order of :data:`SEGMENT_NAMES` (one mesh shape and one set
#: of contact-sphere rows each: left and right share them, mirrored)
SIDE_FREE_SEGMENT_NAMES: tuple[str, ...] = tuple(dict.fromkeys(side_free_name(s) for s in SEGMENT_NAMES))


def lateral_sign(segment: str) -> float:
    """Sign of the hbexu y axis towards the segment's side: -1 right, +1 left, 0 central."""
    if segment.startswith("right_"):
        return -1.0
    if segment.startswith("left_"):
        return 1.0
    return 0.0


#: ATB frame (x forward, y right, z down) to hbexu frame (x forward, y left, z up).
ATB_TO_HBEXU: NDArray[np.float64] = np.diag([1.0, -1.0, -1.0])
#: The deck's foot frame is the standing shank frame pitched +90 deg about the ATB y axis.
ATB_FOOT_TO_HBEXU: NDArray[np.float64] = ATB_TO_HBEXU @ rot_y(np.pi / 2)

SEGMENT_COLUMNS = {
    "segment", "atb_segment", "mass_kg", "Ixx_kgm2", "Iyy_kgm2", "Izz_kgm2",
    "ellipsoid_ax_m", "ellipsoid_ay_m", "ellipsoid_az_m",
    "ellipsoid_cx_m", "ellipsoid_cy_m", "ellipsoid_cz_m",
    "principal_yaw_deg", "principal_pitch_deg", "principal_roll_deg",
}


def _frozen(values: Iterable[float] | NDArray[np.float64], shape: tuple[int, ...]) -> NDArray[np.float64]:
    array = np.array(values, dtype=float).reshape(shape)
    array.setflags(write=False)
    return array


@dataclass(frozen=True)
class SegmentParameters:
    """Rigid-body parameters of one segment.

    Attributes
    ----------
    name : str
        One of :data:`SEGMENT_NAMES`.
    mass_kg : float
        Segment mass, kg.
    inertia_kg_m2 : (3, 3) float
        Inertia about the segment CG, expressed in the segment frame, kg m^2.
    ellipsoid_semi_axes_m : (3,) float
        Semi-axes of the contact ellipsoid along the segment x, y, z axes, m.
    ellipsoid_centre_m : (3,) float
        Centre of the contact ellipsoid in the segment frame (origin at the CG), m.
    """

    name: str
    mass_kg: float
    inertia_kg_m2: NDArray[np.float64] = field(repr=False)
    ellipsoid_semi_axes_m: NDArray[np.float64] = field(repr=False)
    ellipsoid_centre_m: NDArray[np.float64] = field(repr=False)

    def __post_init__(self) -> None:
        if self.name not in SEGMENT_NAMES:
            raise HbexuInputError(f"unknown segment {self.name!r}; allowed: {list(SEGMENT_NAMES)}")
        if not (np.isfinite(self.mass_kg) and self.mass_kg > 0.0):
            raise HbexuInputError(f"segment {self.name!r}: mass must be > 0 kg, got {self.mass_kg}")
        object.__setattr__(self, "inertia_kg_m2", check_inertia(self.inertia_kg_m2, f"segment {self.name!r}"))
        axes = _frozen(self.ellipsoid_semi_axes_m, (3,))
        if not np.all(np.isfinite(axes)) or np.any(axes <= 0.0):
            raise HbexuInputError(f"segment {self.name!r}: ellipsoid semi-axes must be > 0 m, got {axes.tolist()}")
        object.__setattr__(self, "ellipsoid_semi_axes_m", axes)
        centre = _frozen(self.ellipsoid_centre_m, (3,))
        if not np.all(np.isfinite(centre)):
            raise HbexuInputError(f"segment {self.name!r}: ellipsoid centre must be finite, got {centre.tolist()}")
        object.__setattr__(self, "ellipsoid_centre_m", centre)

    def scaled(self, mass_factor: float, length_factor: float) -> "SegmentParameters":
        """The segment of a subject scaled in mass and length (inertia by mass x length^2)."""
        return SegmentParameters(
            name=self.name,
            mass_kg=self.mass_kg * mass_factor,
            inertia_kg_m2=self.inertia_kg_m2 * mass_factor * length_factor**2,
            ellipsoid_semi_axes_m=self.ellipsoid_semi_axes_m * length_factor,
            ellipsoid_centre_m=self.ellipsoid_centre_m * length_factor,
        )


def atb_to_hbexu_rotation(segment: str) -> NDArray[np.float64]:
    """Rotation taking vectors in the deck's frame of ``segment`` to its hbexu frame."""
    return ATB_FOOT_TO_HBEXU if segment.endswith("_foot") else ATB_TO_HBEXU


def segments_from_table(rows: list[Mapping[str, str]], source: str) -> dict[str, SegmentParameters]:
    """Validate GEBOD-style segment rows (ATB frame) and convert them to the hbexu frame."""
    segments: dict[str, SegmentParameters] = {}
    for label, name, row in table_rows(rows, SEGMENT_COLUMNS, source, "segment", SEGMENT_NAMES):
        if name in segments:
            raise HbexuInputError(f"{source}: segment {name!r} appears twice")

        def number(key: str, **checks: bool) -> float:
            return parse_float(row[key], source, f"segment {name!r} {key}", **checks)

        moments = [number(k, positive=True) for k in ("Ixx_kgm2", "Iyy_kgm2", "Izz_kgm2")]
        principal = yaw_pitch_roll(*np.radians([number("principal_yaw_deg"), number("principal_pitch_deg"),
                                                 number("principal_roll_deg")]))
        to_hbexu = atb_to_hbexu_rotation(name)
        inertia_atb = inertia_from_principal(moments, principal)
        semi_axes_atb = [number(k, positive=True) for k in ("ellipsoid_ax_m", "ellipsoid_ay_m", "ellipsoid_az_m")]
        centre_atb = [number(k) for k in ("ellipsoid_cx_m", "ellipsoid_cy_m", "ellipsoid_cz_m")]
        try:
            segments[name] = SegmentParameters(
                name=name,
                mass_kg=number("mass_kg", positive=True),
                inertia_kg_m2=to_hbexu @ inertia_atb @ to_hbexu.T,
                # to_hbexu is a signed permutation: semi-axes are permuted, not mixed
                ellipsoid_semi_axes_m=np.abs(to_hbexu) @ np.array(semi_axes_atb),
                ellipsoid_centre_m=to_hbexu @ np.array(centre_atb),
            )
        except HbexuInputError as error:
            raise HbexuInputError(f"{source}: {error}") from None
    missing = [n for n in SEGMENT_NAMES if n not in segments]
    if missing:
        raise HbexuInputError(f"{source}: missing segment(s) {missing}")
    return segments


def gebod_segments() -> dict[str, SegmentParameters]:
    """The GEBOD V.2 50th-percentile male segments (78.72 kg, unscaled), hbexu frame."""
    name = "gebod_50th_male_segments.csv"
    return segments_from_table(read_table(name), name)

"""Mesh-shape tables: the loft axis and the cross-section stations of every segment's visual mesh.

Two shipped tables describe the shapes (``hbexu/data/mesh_axes.csv``, ``hbexu/data/mesh_sections.csv``).
Every length in them is a fraction of the segment's own GEBOD contact ellipsoid or a parameter along
the segment's joint-to-joint axis, so the meshes follow the subject's anthropometry and scale with it.
Limb rows are written once (``upper_leg``, ...) for both sides; ``offset_lateral`` is positive towards
the side of the body the limb belongs to (hbexu ``-y`` for the right, ``+y`` for the left limbs).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Mapping

import numpy as np
from numpy.typing import NDArray

from hbexu.bodies.segments import SIDE_FREE_SEGMENT_NAMES, side_free_name
from hbexu.data import check_columns, parse_float, read_table, table_rows
from hbexu.errors import HbexuInputError
from hbexu.joints.specs import JOINT_NAMES
from hbexu.subject import Subject

AXES_FILE = "mesh_axes.csv"
SECTIONS_FILE = "mesh_sections.csv"
ELLIPSOID_ANCHORS = ("ellipsoid_top", "ellipsoid_bottom", "ellipsoid_front", "ellipsoid_back")
NORMALS = ("x", "z")
MATERIALS = ("skin", "hair", "shirt", "trousers", "shoe")
AXIS_COLUMNS = {"segment", "start", "end", "normal", "start_pole_t", "end_pole_t"}
SECTION_COLUMNS = {"segment", "t", "offset_p", "offset_lateral", "extent_p_pos", "extent_p_neg", "extent_q",
                   "exponent", "material"}


#: one mesh shape per side-free segment name
SHAPE_NAMES: tuple[str, ...] = SIDE_FREE_SEGMENT_NAMES
ANCHOR_JOINTS: tuple[str, ...] = tuple(dict.fromkeys(side_free_name(j) for j in JOINT_NAMES))


@dataclass(frozen=True)
class Station:
    """One cross-section of a segment mesh.

    Attributes
    ----------
    t : float
        Position along the segment axis: 0 at the start anchor, 1 at the end anchor.
    offset_p, offset_lateral : float
        Section centre relative to the axis point, along ``p`` (x for vertical segments, z for the feet)
        in units of the ellipsoid semi-axis along ``p``, and towards the body side in units of the
        ellipsoid's y semi-axis.
    extent_p_pos, extent_p_neg, extent_q : float
        Half-extents of the section from its centre along +p, -p and +-y, same units, > 0.
    exponent : float
        Superellipse exponent of the section (2: ellipse).
    material : str
        Surface material from the station towards larger ``t`` (one of :data:`MATERIALS`).
    """

    t: float
    offset_p: float
    offset_lateral: float
    extent_p_pos: float
    extent_p_neg: float
    extent_q: float
    exponent: float
    material: str

    def __post_init__(self) -> None:
        for name in ("extent_p_pos", "extent_p_neg", "extent_q"):
            if not getattr(self, name) > 0.0:
                raise HbexuInputError(f"station t={self.t}: {name} must be > 0, got {getattr(self, name)}")
        if not 1.0 <= self.exponent <= 10.0:
            raise HbexuInputError(f"station t={self.t}: exponent must be in [1, 10], got {self.exponent}")
        if self.material not in MATERIALS:
            raise HbexuInputError(f"station t={self.t}: unknown material {self.material!r}; allowed: {list(MATERIALS)}")


@dataclass(frozen=True)
class SegmentShape:
    """Axis and cross-sections of one (side-free) segment shape.

    Attributes
    ----------
    name : str
        Side-free segment name, one of :data:`SHAPE_NAMES`.
    start, end : str
        Anchors of the axis: a side-free joint name (its centre in this segment's frame) or one of
        :data:`ELLIPSOID_ANCHORS` (the ellipsoid's extreme point along +-z or +-x).
    normal : str
        Segment-frame axis normal to the cross-sections: ``"z"`` (sections in the x-y plane, p = x) or
        ``"x"`` (sections in the y-z plane, p = z; the feet).
    start_pole_t, end_pole_t : float
        Axis parameter of the two pole vertices closing the mesh.
    stations : tuple of Station
        Cross-sections with strictly increasing ``t``, between the poles.
    """

    name: str
    start: str
    end: str
    normal: str
    start_pole_t: float
    end_pole_t: float
    stations: tuple[Station, ...] = field(repr=False)

    def __post_init__(self) -> None:
        if self.name not in SHAPE_NAMES:
            raise HbexuInputError(f"unknown mesh shape {self.name!r}; allowed: {list(SHAPE_NAMES)}")
        for role in ("start", "end"):
            anchor = getattr(self, role)
            if anchor not in ELLIPSOID_ANCHORS and anchor not in ANCHOR_JOINTS:
                raise HbexuInputError(f"mesh shape {self.name!r}: unknown {role} anchor {anchor!r}; allowed: "
                                      f"{list(ANCHOR_JOINTS) + list(ELLIPSOID_ANCHORS)}")
        if self.normal not in NORMALS:
            raise HbexuInputError(f"mesh shape {self.name!r}: normal must be one of {NORMALS}, got {self.normal!r}")
        ts = [s.t for s in self.stations]
        if len(ts) < 2 or np.any(np.diff(ts) <= 0.0):
            raise HbexuInputError(f"mesh shape {self.name!r}: needs >= 2 stations with increasing t, got {ts}")
        if not self.start_pole_t <= ts[0] or not self.end_pole_t >= ts[-1]:
            raise HbexuInputError(f"mesh shape {self.name!r}: poles must lie outside the stations, got start pole "
                                  f"{self.start_pole_t}, stations {ts[0]}..{ts[-1]}, end pole {self.end_pole_t}")
        if side_free_name(self.name) == self.name and self.name in ("pelvis", "abdomen", "thorax", "neck", "head"):
            lateral = [s.offset_lateral for s in self.stations if s.offset_lateral != 0.0]
            if lateral:
                raise HbexuInputError(f"mesh shape {self.name!r}: a central segment must be symmetric, "
                                      f"offset_lateral must be 0, got {lateral}")

    def column(self, name: str) -> NDArray[np.float64]:
        """One numeric station column as an array, shape (n_stations,)."""
        return np.array([getattr(s, name) for s in self.stations], dtype=float)


def shapes_from_tables(axis_rows: list[Mapping[str, str]], section_rows: list[Mapping[str, str]],
                       axis_source: str = AXES_FILE, section_source: str = SECTIONS_FILE
                       ) -> Mapping[str, SegmentShape]:
    """Validate the two mesh-shape tables into one :class:`SegmentShape` per side-free segment name."""
    stations: dict[str, list[Station]] = {}
    for label, name, row in table_rows(section_rows, SECTION_COLUMNS, section_source, "segment", SHAPE_NAMES):

        def number(key: str) -> float:
            return parse_float(row[key], section_source, f"segment {name!r} {label} {key}")

        try:
            stations.setdefault(name, []).append(Station(
                t=number("t"), offset_p=number("offset_p"), offset_lateral=number("offset_lateral"),
                extent_p_pos=number("extent_p_pos"), extent_p_neg=number("extent_p_neg"),
                extent_q=number("extent_q"), exponent=number("exponent"), material=row["material"]))
        except HbexuInputError as error:
            raise HbexuInputError(f"{section_source}: segment {name!r}: {error}") from None
    shapes: dict[str, SegmentShape] = {}
    for index, row in enumerate(axis_rows):
        label = f"row {index + 1} ({row.get('segment', '?')!r})"
        check_columns(dict(row), AXIS_COLUMNS, axis_source, label)
        name = row["segment"]
        if name in shapes:
            raise HbexuInputError(f"{axis_source}: segment {name!r} appears twice")
        if name not in stations:
            raise HbexuInputError(f"{section_source}: no stations for segment {name!r}")
        try:
            shapes[name] = SegmentShape(
                name=name, start=row["start"], end=row["end"], normal=row["normal"],
                start_pole_t=parse_float(row["start_pole_t"], axis_source, f"{name} start_pole_t"),
                end_pole_t=parse_float(row["end_pole_t"], axis_source, f"{name} end_pole_t"),
                stations=tuple(stations[name]))
        except HbexuInputError as error:
            raise HbexuInputError(f"{axis_source}: {error}") from None
    missing = [n for n in SHAPE_NAMES if n not in shapes]
    if missing:
        raise HbexuInputError(f"{axis_source}: missing segment(s) {missing}")
    extra = sorted(set(stations) - set(shapes))
    if extra:
        raise HbexuInputError(f"{section_source}: stations for segment(s) {extra} without an axis row in {axis_source}")
    return MappingProxyType(shapes)


def segment_shapes() -> Mapping[str, SegmentShape]:
    """The shipped mesh shapes, by side-free segment name."""
    return shapes_from_tables(read_table(AXES_FILE), read_table(SECTIONS_FILE))


def anchor_point_m(subject: Subject, segment: str, anchor: str) -> NDArray[np.float64]:
    """Position of an axis anchor in the frame of ``segment`` (origin at its CG), m, shape (3,).

    A joint anchor is the centre of the joint of that side-free name that ``segment`` takes part in;
    an ellipsoid anchor is the extreme point of the segment's contact ellipsoid along +-z or +-x.
    """
    params = subject.segment(segment)
    centre, axes = params.ellipsoid_centre_m, params.ellipsoid_semi_axes_m
    offsets = {"ellipsoid_top": (2, 1.0), "ellipsoid_bottom": (2, -1.0),
               "ellipsoid_front": (0, 1.0), "ellipsoid_back": (0, -1.0)}
    if anchor in offsets:
        axis, sign = offsets[anchor]
        point = np.array(centre)
        point[axis] += sign * axes[axis]
        return point
    prefix = segment[: len(segment) - len(side_free_name(segment))]
    for name in (prefix + anchor, anchor):
        if name in subject.joints:
            joint = subject.joints[name]
            if joint.parent == segment:
                return np.array(joint.parent_position_m)
            if joint.child == segment:
                return np.array(joint.child_position_m)
    raise HbexuInputError(f"segment {segment!r} takes part in no joint {anchor!r}")

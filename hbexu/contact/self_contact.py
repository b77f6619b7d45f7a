"""Self-contact: which spheres of the body can touch each other (``hbexu/data/self_contact.csv``)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Mapping

import numpy as np

from hbexu.bodies.pose import SegmentPose
from hbexu.bodies.segments import side_free_name
from hbexu.contact.spheres import ContactSphere
from hbexu.data import read_table, table_rows
from hbexu.errors import HbexuInputError
from hbexu.subject import Subject

SELF_CONTACT_FILE = "self_contact.csv"
SIDES = ("same", "both", "cross", "left-right")
#: sphere pairs of jointed segments closer than this in the reference posture are left out, m
JOINT_CLEARANCE_M = 0.03


@dataclass(frozen=True)
class SpherePair:
    """Two contact spheres of different segments that may touch: (segment, index in its tuple) each."""

    segment_a: str
    index_a: int
    segment_b: str
    index_b: int


def _segments_of_kind(kind: str, segments: Mapping[str, object]) -> list[str]:
    return [name for name in segments if side_free_name(name) == kind]


def _side(segment: str) -> str:
    return segment.split("_", 1)[0] if segment.startswith(("left_", "right_")) else ""


def self_contact_segment_pairs(subject: Subject) -> list[tuple[str, str]]:
    """Segment pairs of the self-contact table, sides expanded."""
    kinds = {side_free_name(name) for name in subject.segments}
    pairs: list[tuple[str, str]] = []
    for label, _, row in table_rows(read_table(SELF_CONTACT_FILE), {"segment_a", "segment_b", "side", "why"},
                                    SELF_CONTACT_FILE, "segment_a", kinds):
        if row["segment_b"] not in kinds:
            raise HbexuInputError(f"{SELF_CONTACT_FILE}: {label}: unknown segment_b {row['segment_b']!r}; "
                                  f"allowed: {sorted(kinds)}")
        if row["side"] not in SIDES:
            raise HbexuInputError(f"{SELF_CONTACT_FILE}: {label}: side must be one of {list(SIDES)}, "
                                  f"got {row['side']!r}")
        for a in _segments_of_kind(row["segment_a"], subject.segments):
            for b in _segments_of_kind(row["segment_b"], subject.segments):
                side_a, side_b = _side(a), _side(b)
                keep = {"both": True,
                        "same": not side_a or not side_b or side_a == side_b,
                        "cross": bool(side_a and side_b and side_a != side_b),
                        "left-right": side_a == "left" and side_b == "right"}[row["side"]]
                if keep and a != b and (b, a) not in pairs and (a, b) not in pairs:
                    pairs.append((a, b))
    return pairs


def self_contact_pairs(subject: Subject, spheres: Mapping[str, tuple[ContactSphere, ...]],
                       poses: Mapping[str, SegmentPose]) -> tuple[SpherePair, ...]:
    """The sphere pairs that may touch, for a body in the reference ``poses``.

    Raises when two spheres of segments that do not share a joint overlap in ``poses``: contact would
    push them apart at the start (the postures are chosen so that they do not).
    """
    joined = {frozenset((joint.parent, joint.child)) for joint in subject.joints.values()}
    centres = {segment: [sphere.global_centre_m(poses[segment].position_m, poses[segment].rotation)
                         for sphere in spheres[segment]] for segment in spheres if segment in poses}
    result = []
    for a, b in self_contact_segment_pairs(subject):
        adjacent = frozenset((a, b)) in joined
        for i, sphere_a in enumerate(spheres[a]):
            for j, sphere_b in enumerate(spheres[b]):
                gap = float(np.linalg.norm(centres[a][i] - centres[b][j])) - sphere_a.radius_m - sphere_b.radius_m
                if adjacent and gap < JOINT_CLEARANCE_M:
                    continue
                if gap < 0:
                    raise HbexuInputError(f"self-contact: sphere {i} of {a} and sphere {j} of {b} overlap by "
                                          f"{-gap * 1e3:.1f} mm in the initial posture; choose a posture where "
                                          f"they do not")
                result.append(SpherePair(a, i, b, j))
    return tuple(result)

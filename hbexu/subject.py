"""A subject: the GEBOD 50th-percentile male scaled to a stature and a mass.

Scaling: every mass by ``mass_kg / 78.72 kg``, every length (joint centres, contact ellipsoids) by
``stature_m / 1.7737 m`` (the stacked standing height of the deck), every inertia by
mass factor x length factor^2. The joint stops keep the table's stiffness and damping, except that a stop
damping too large for an explicit step on a small subject's light segment is reduced
(:func:`stable_stop_damping`). The default is the paper's Robbins (1983) average male, 77 kg and
1.79 m, for which GEBOD stands in (see ``hbexu/data/PROVENANCE.md``).
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from functools import lru_cache
from types import MappingProxyType
from typing import Mapping

import numpy as np

from hbexu.bodies.segments import SEGMENT_NAMES, SegmentParameters, gebod_segments
from hbexu.errors import HbexuInputError
from hbexu.joints.specs import JOINT_NAMES, JointSpec, gebod_joints
from hbexu.kinematics import standing_stature_m
from hbexu.stability import largest_stable_damping

ROBBINS_AVERAGE_MALE_STATURE_M = 1.79
ROBBINS_AVERAGE_MALE_MASS_KG = 77.0
STATURE_RANGE_M = (1.0, 2.3)
MASS_RANGE_KG = (30.0, 250.0)


@dataclass(frozen=True)
class Subject:
    """An immutable body-model description.

    Attributes
    ----------
    name : str
        Label of the subject.
    stature_m : float
        Standing height, floor to vertex, m.
    mass_kg : float
        Total body mass, kg.
    segments : Mapping[str, SegmentParameters]
        The 15 segments, hbexu frame.
    joints : Mapping[str, JointSpec]
        The 14 joints.
    mass_factor, length_factor : float
        Scale factors applied to the GEBOD data.
    """

    name: str
    stature_m: float
    mass_kg: float
    segments: Mapping[str, SegmentParameters] = field(repr=False)
    joints: Mapping[str, JointSpec] = field(repr=False)
    mass_factor: float = 1.0
    length_factor: float = 1.0

    def __post_init__(self) -> None:
        if tuple(sorted(self.segments)) != tuple(sorted(SEGMENT_NAMES)):
            raise HbexuInputError(f"subject needs segments {list(SEGMENT_NAMES)}, got {sorted(self.segments)}")
        if tuple(sorted(self.joints)) != tuple(sorted(JOINT_NAMES)):
            raise HbexuInputError(f"subject needs joints {list(JOINT_NAMES)}, got {sorted(self.joints)}")
        object.__setattr__(self, "segments", MappingProxyType({n: self.segments[n] for n in SEGMENT_NAMES}))
        object.__setattr__(self, "joints", MappingProxyType({n: self.joints[n] for n in JOINT_NAMES}))

    def segment(self, name: str) -> SegmentParameters:
        """One segment by name."""
        if name not in self.segments:
            raise HbexuInputError(f"unknown segment {name!r}; allowed: {list(SEGMENT_NAMES)}")
        return self.segments[name]

    def joint(self, name: str) -> JointSpec:
        """One joint by name."""
        if name not in self.joints:
            raise HbexuInputError(f"unknown joint {name!r}; allowed: {list(JOINT_NAMES)}")
        return self.joints[name]


def _check_range(value: float, allowed: tuple[float, float], label: str, unit: str) -> float:
    try:
        number = float(value)
    except (TypeError, ValueError):
        number = None
    if number is None or isinstance(value, str):
        raise HbexuInputError(f"{label} must be a number in [{allowed[0]}, {allowed[1]}] {unit}, got {value!r}")
    if not allowed[0] <= number <= allowed[1]:
        raise HbexuInputError(f"{label} must be in [{allowed[0]}, {allowed[1]}] {unit}, got {value!r}")
    return number


def scale_subject(segments: Mapping[str, SegmentParameters], joints: Mapping[str, JointSpec],
                  stature_m: float, mass_kg: float, name: str | None = None) -> Subject:
    """Scale a body description to the given stature and total mass."""
    stature = _check_range(stature_m, STATURE_RANGE_M, "stature", "m")
    mass = _check_range(mass_kg, MASS_RANGE_KG, "mass", "kg")
    mass_factor = mass / sum(s.mass_kg for s in segments.values())
    length_factor = stature / standing_stature_m(segments, joints)
    scaled = {n: s.scaled(mass_factor, length_factor) for n, s in segments.items()}
    return Subject(
        name=name or f"GEBOD 50th-percentile male scaled to {stature:.3f} m, {mass:.1f} kg", stature_m=stature, mass_kg=mass,
        segments=scaled, joints=stable_stop_damping(scaled, {n: j.scaled(length_factor) for n, j in joints.items()}),
        mass_factor=mass_factor, length_factor=length_factor)


def stable_stop_damping(segments: Mapping[str, SegmentParameters], joints: Mapping[str, JointSpec]
                        ) -> dict[str, JointSpec]:
    """The joints with their stop damping reduced where a segment would get more damping than an explicit step
    can carry (:mod:`hbexu.stability`) with the stops of all its joints on at once.

    A segment's damping is the sum over its joints of the largest joint plus stop damping of any axis; the bound
    uses its least principal moment of inertia. The stops' damping does not scale with the subject while the
    inertias do: the abdomen, held between the lumbar and the waist stops (2 x 40.6 N m s/rad), is inside the
    bound for the 1.79 m / 77 kg subject (0.88 of it) but not for 1.50 m / 50 kg (1.93): there its spine,
    pushed past both stops, spun up to 300 rad/s. A joint's stop damping is scaled by the smaller factor of its
    two segments; joints that need no reduction are returned unchanged."""
    factor = {}
    for name, segment in segments.items():
        limits = [joint.limits for joint in joints.values() if name in (joint.parent, joint.child) and joint.limits]
        damping = sum(max(limit.joint_damping_Nms_per_rad + limit.stop_damping_Nms_per_rad for limit in axes)
                      for axes in limits)
        stop = sum(max(limit.stop_damping_Nms_per_rad for limit in axes) for axes in limits)
        allowed = largest_stable_damping(float(np.linalg.eigvalsh(segment.inertia_kg_m2).min()))
        # only the stop damping is reduced (a segment whose joints have none keeps what it has)
        factor[name] = 1.0 if damping <= allowed or stop <= 0.0 else max(0.0, 1.0 - (damping - allowed) / stop)
    stable = {}
    for name, joint in joints.items():
        scale = min(factor[joint.parent], factor[joint.child])
        stable[name] = joint if scale == 1.0 else replace(joint, limits=tuple(
            replace(limit, stop_damping_Nms_per_rad=limit.stop_damping_Nms_per_rad * scale) for limit in joint.limits))
    return stable


def make_subject(stature_m: float = ROBBINS_AVERAGE_MALE_STATURE_M,
                 mass_kg: float = ROBBINS_AVERAGE_MALE_MASS_KG, name: str | None = None) -> Subject:
    """The GEBOD 50th-percentile male scaled to ``stature_m`` (m) and ``mass_kg`` (kg).

    The defaults give the paper's Robbins (1983) average male, 1.79 m and 77 kg. A subject is immutable (its
    arrays read-only), so one made before is handed out again (10 ms; a run asks for it twice, a study's
    worker for every case).
    """
    if all(isinstance(value, (int, float, str, type(None))) for value in (stature_m, mass_kg, name)):
        return _made_subject(stature_m, mass_kg, name)
    return scale_subject(gebod_segments(), gebod_joints(), stature_m, mass_kg, name)  # says what is wrong


@lru_cache(maxsize=64)
def _made_subject(stature_m: float, mass_kg: float, name: str | None) -> Subject:
    return scale_subject(gebod_segments(), gebod_joints(), stature_m, mass_kg, name)

"""Assembly: one call builds the named Exudyn system of a subject in a posture."""

from __future__ import annotations

from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any, Mapping

import numpy as np
from numpy.typing import ArrayLike

from hbexu.assembly.formulation import JOINT_CONSTRAINTS, Formulation, formulation_named
from hbexu.bodies.exudyn_bodies import add_segment_body
from hbexu.connectors.limits import LIMIT_MODES
from hbexu.connectors.penalty import PenaltyJointParameters
from hbexu.errors import HbexuInputError
from hbexu.joints.specs import RevoluteJointSpec
from hbexu.kinematics import SegmentPose, place_on_floor
from hbexu.posture import Posture, standing
from hbexu.subject import Subject
from hbexu.units import STANDARD_GRAVITY_M_S2

GRAVITY_M_S2 = STANDARD_GRAVITY_M_S2


@dataclass(frozen=True)
class HumanModel:
    """The Exudyn items of one assembled body model, found by segment and joint name.

    Attributes
    ----------
    subject : Subject
        The body description that was built.
    posture : Posture
        The initial posture.
    initial_poses : Mapping[str, SegmentPose]
        Initial global pose of each segment.
    nodes, bodies : Mapping[str, Any]
        Exudyn node and object index of each segment.
    joints : Mapping[str, Any]
        Exudyn object index of each joint constraint.
    joint_markers : Mapping[str, tuple]
        Parent and child joint-frame marker of each joint.
    limits : Mapping[str, Any]
        Exudyn object index of each joint-limit connector (empty with limit mode ``"off"``).
    limit_mode : str
        ``"symbolic"``, ``"python"`` or ``"off"``.
    formulation : Formulation
        How the model was built (:mod:`hbexu.assembly.formulation`): joint constraints (Euler-parameter
        nodes, implicit solvers) or penalty joints (rotation-vector Lie-group nodes, explicit solvers).
    gravity_m_s2 : (3,) float
        Gravity applied to every segment, global frame, m/s^2.
    penalty : PenaltyJointParameters
        The penalty joints' parameters (used by the penalty formulation only).
    """

    subject: Subject
    posture: Posture
    initial_poses: Mapping[str, SegmentPose] = field(repr=False)
    nodes: Mapping[str, Any] = field(repr=False)
    bodies: Mapping[str, Any] = field(repr=False)
    joints: Mapping[str, Any] = field(repr=False)
    joint_markers: Mapping[str, tuple[Any, Any]] = field(repr=False)
    limits: Mapping[str, Any] = field(repr=False)
    limit_mode: str
    formulation: Formulation
    gravity_m_s2: tuple[float, float, float]
    penalty: PenaltyJointParameters = PenaltyJointParameters()
    # symbolic expression trees and Python user functions must outlive the system
    _user_functions: tuple[Any, ...] = field(repr=False, default=())

    def body(self, segment: str) -> Any:
        """Exudyn object index of a segment's rigid body."""
        if segment not in self.bodies:
            raise HbexuInputError(f"unknown segment {segment!r}; allowed: {list(self.bodies)}")
        return self.bodies[segment]


def _check_posture(subject: Subject, posture: Posture) -> None:
    for joint_name, angles in posture.joint_angles_rad.items():
        joint = subject.joint(joint_name)
        if isinstance(joint, RevoluteJointSpec) and (abs(angles[0]) > 0.0 or abs(angles[2]) > 0.0):
            raise HbexuInputError(f"posture {posture.name!r}: revolute joint {joint_name!r} rotates about y only, "
                                  f"got rotation vector {angles.tolist()} rad")


def build_model(mbs: Any, subject: Subject, posture: Posture | None = None, *,
                position_xy_m: ArrayLike = (0.0, 0.0), heading_rad: float = 0.0, floor_z_m: float = 0.0,
                gravity: bool = True, limit_mode: str = "symbolic",
                initial_velocity_m_s: ArrayLike = (0.0, 0.0, 0.0),
                initial_angular_velocity_rad_s: ArrayLike = (0.0, 0.0, 0.0),
                formulation: Formulation | str = JOINT_CONSTRAINTS, penalty: PenaltyJointParameters | None = None,
                poses: Mapping[str, SegmentPose] | None = None, prefix: str = "") -> HumanModel:
    """Add the body model to an Exudyn ``MainSystem``; every item is named ``prefix + meaningful name``.

    Parameters
    ----------
    mbs : exudyn.MainSystem
        The system to add to.
    subject : Subject
        Body description (:func:`hbexu.make_subject`).
    posture : Posture, optional
        Initial joint angles; standing by default.
    position_xy_m : (2,) float
        Global horizontal position of the pelvis CG, m.
    heading_rad : float
        Rotation of the body about the global z axis (0: facing +x), rad.
    floor_z_m : float
        Height of the floor the lowest body point is placed on, m.
    gravity : bool
        Apply gravity (standard gravity, 9.80665 m/s^2, along global -z) to every segment.
    limit_mode : {"symbolic", "python", "off"}
        Joint-limit connectors with compiled symbolic user functions, with plain-Python user functions
        (same law, for checking) or none.
    initial_velocity_m_s, initial_angular_velocity_rad_s : (3,) float
        Initial rigid-body motion of the whole body, global frame: velocity of the pelvis CG, m/s, and
        angular velocity, rad/s (each segment gets ``v + w x (r - r_pelvis)``).
    formulation : Formulation or {"constraints", "penalty"}
        The formulation (or its name; :func:`hbexu.assembly.formulation.formulation_for` gives the one a
        solver runs): joints as Exudyn constraints (Euler-parameter nodes; implicit generalized-alpha) or as
        penalty connectors carrying the limit law too (rotation-vector Lie-group nodes; no algebraic
        equations, so explicit solvers such as RK44 can run the model). See :mod:`hbexu.connectors.penalty`.
    penalty : PenaltyJointParameters, optional
        Penalty stiffness and damping for the penalty joints (defaults otherwise).
    poses : Mapping[str, SegmentPose], optional
        Initial global pose of every segment, instead of placing the posture on the floor (e.g. a body
        settled on the road); ``posture`` then only names the posture.
    prefix : str
        Prefix of every item name, to put several models in one system.
    """
    if limit_mode not in LIMIT_MODES:
        raise HbexuInputError(f"limit_mode must be one of {list(LIMIT_MODES)}, got {limit_mode!r}")
    formulation = formulation_named(formulation)
    formulation.check_limit_mode(limit_mode)
    penalty = penalty or PenaltyJointParameters()
    posture = posture or standing()
    _check_posture(subject, posture)
    if poses is None:
        poses = place_on_floor(subject.segments, subject.joints, posture.joint_angles_rad, position_xy_m,
                               heading_rad, floor_z_m)
    elif set(poses) != set(subject.segments):
        raise HbexuInputError(f"poses must give every segment {sorted(subject.segments)}, got {sorted(poses)}")
    velocity = np.asarray(initial_velocity_m_s, dtype=float).reshape(3)
    omega = np.asarray(initial_angular_velocity_rad_s, dtype=float).reshape(3)
    gravity_vector = (0.0, 0.0, -GRAVITY_M_S2) if gravity else (0.0, 0.0, 0.0)
    root = poses["pelvis"].position_m

    nodes, bodies = {}, {}
    for name, segment in subject.segments.items():
        pose = poses[name]
        items = add_segment_body(mbs, segment, pose, velocity_m_s=velocity + np.cross(omega, pose.position_m - root),
                                 angular_velocity_rad_s=omega, gravity_m_s2=gravity_vector if gravity else None,
                                 node_type=formulation.node_type, prefix=prefix)
        nodes[name], bodies[name] = items.node, items.body

    joints, markers, limits, keep = {}, {}, {}, []
    for name, spec in subject.joints.items():
        items = formulation.add_body_joint(mbs, subject, spec, bodies, limit_mode, penalty, prefix)
        joints[name], markers[name] = items.joint, (items.parent_marker, items.child_marker)
        if items.limit is not None:
            limits[name] = items.limit
        if items.user_function is not None:
            keep.append(items.user_function)

    return HumanModel(
        subject=subject, posture=posture, initial_poses=MappingProxyType(poses),
        nodes=MappingProxyType(nodes), bodies=MappingProxyType(bodies), joints=MappingProxyType(joints),
        joint_markers=MappingProxyType(markers), limits=MappingProxyType(limits), limit_mode=limit_mode,
        formulation=formulation,
        gravity_m_s2=gravity_vector, penalty=penalty, _user_functions=tuple(keep))

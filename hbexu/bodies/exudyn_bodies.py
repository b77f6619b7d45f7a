"""Exudyn rigid bodies for segments: node at the CG, inertia about the CG, optional gravity."""

from __future__ import annotations

from typing import Any, NamedTuple

import numpy as np
from numpy.typing import ArrayLike

from hbexu.bodies.pose import SegmentPose
from hbexu.bodies.segments import SegmentParameters
from hbexu.rotations import matrix_to_rotation_vector


class BodyItems(NamedTuple):
    """Exudyn node and object index of one segment."""

    node: Any
    body: Any


def add_segment_body(mbs: Any, segment: SegmentParameters, pose: SegmentPose, *,
                     velocity_m_s: ArrayLike = (0.0, 0.0, 0.0),
                     angular_velocity_rad_s: ArrayLike = (0.0, 0.0, 0.0),
                     gravity_m_s2: ArrayLike | None = None, node_type: str = "euler_parameters",
                     prefix: str = "") -> BodyItems:
    """Add one segment as a rigid body with its node at the CG.

    ``velocity_m_s`` (of the CG) and ``angular_velocity_rad_s`` are initial values in the global frame;
    ``gravity_m_s2`` (global frame) adds a mass-proportional load when given. ``node_type``:
    ``"euler_parameters"`` (implicit solvers, with joint constraints) or ``"rotation_vector"``
    (Lie-group node, required by Exudyn's explicit solvers).
    """
    from exudyn.itemInterface import (LoadMassProportional, MarkerBodyMass, NodeRigidBodyEP, NodeRigidBodyRotVecLG,
                                      ObjectRigidBody, VNodeRigidBodyEP, VNodeRigidBodyRotVecLG)
    from exudyn.rigidBodyUtilities import AngularVelocity2EulerParameters_t, RotationMatrix2EulerParameters

    velocity = np.asarray(velocity_m_s, dtype=float).reshape(3)
    omega = np.asarray(angular_velocity_rad_s, dtype=float).reshape(3)
    if node_type == "euler_parameters":
        ep = RotationMatrix2EulerParameters(pose.rotation)
        node = mbs.AddNode(NodeRigidBodyEP(
            name=f"{prefix}{segment.name}_node", referenceCoordinates=list(pose.position_m) + list(ep),
            initialVelocities=list(velocity) + list(AngularVelocity2EulerParameters_t(omega, ep)),
            visualization=VNodeRigidBodyEP(show=False)))
    elif node_type == "rotation_vector":
        # the Lie-group node's velocity coordinates hold the angular velocity in the body frame
        node = mbs.AddNode(NodeRigidBodyRotVecLG(
            name=f"{prefix}{segment.name}_node",
            referenceCoordinates=list(pose.position_m) + list(matrix_to_rotation_vector(pose.rotation)),
            initialVelocities=list(velocity) + list(pose.rotation.T @ omega),
            visualization=VNodeRigidBodyRotVecLG(show=False)))
    else:
        raise ValueError(f"node_type must be 'euler_parameters' or 'rotation_vector', got {node_type!r}")
    inertia = segment.inertia_kg_m2
    body = mbs.AddObject(ObjectRigidBody(
        name=f"{prefix}{segment.name}", nodeNumber=node, mass=segment.mass_kg,
        inertia=[inertia[0, 0], inertia[1, 1], inertia[2, 2], inertia[1, 2], inertia[0, 2], inertia[0, 1]],
        centerOfMass=[0.0, 0.0, 0.0]))
    if gravity_m_s2 is not None:
        marker = mbs.AddMarker(MarkerBodyMass(name=f"{prefix}{segment.name}_mass_marker", bodyNumber=body))
        mbs.AddLoad(LoadMassProportional(name=f"{prefix}{segment.name}_gravity", markerNumber=marker,
                                         loadVector=[float(g) for g in np.asarray(gravity_m_s2).reshape(3)]))
    return BodyItems(node, body)

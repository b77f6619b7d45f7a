"""Test helper: one segment hung from the ground by one of the model's joints."""

from __future__ import annotations

import numpy as np

from hbexu.bodies.exudyn_bodies import add_segment_body
from hbexu.connectors.limits import add_limit_connector
from hbexu.connectors.penalty import PenaltyJointParameters, add_penalty_joint
from hbexu.joints.exudyn_joints import add_joint
from hbexu.kinematics import SegmentPose
from hbexu.rotations import rotation_vector_to_matrix
from hbexu.units import STANDARD_GRAVITY_M_S2


def hang_segment(mbs, subject, joint_name, angle_rad=(0.0, 0.0, 0.0), angular_velocity_rad_s=(0.0, 0.0, 0.0),
                 gravity=True, limit_mode="symbolic", formulation="constraints"):
    """The child segment of ``joint_name`` on that joint, whose parent side is fixed to the ground: an Exudyn
    joint constraint with its limit connector, or (``formulation="penalty"``) the penalty joint connector.

    Returns (body, joint items, limit connector or None); for a penalty joint the joint items' ``joint`` is
    None and the connector is the penalty joint.
    """
    from exudyn.itemInterface import ObjectGround

    joint = subject.joints[joint_name]
    segment = subject.segments[joint.child]
    ground = mbs.AddObject(ObjectGround(name="ground"))
    rotation = rotation_vector_to_matrix(angle_rad)
    centre = np.asarray(joint.parent_position_m)
    position = centre - rotation @ joint.child_position_m
    omega = np.asarray(angular_velocity_rad_s, dtype=float)
    items = add_segment_body(mbs, segment, SegmentPose(position, rotation),
                             velocity_m_s=np.cross(omega, position - centre), angular_velocity_rad_s=omega,
                             gravity_m_s2=(0.0, 0.0, -STANDARD_GRAVITY_M_S2) if gravity else None)
    joint_items = add_joint(mbs, joint, ground, items.body, constraint=formulation == "constraints")
    connector = None
    if formulation == "penalty":
        penalty = PenaltyJointParameters().joint_values(subject.segments[joint.parent], segment)
        connector, keep = add_penalty_joint(mbs, joint, joint_items.parent_marker, joint_items.child_marker,
                                            limit_mode, penalty)
        mbs.variables["keep_alive"] = keep
    elif limit_mode != "off":
        connector, keep = add_limit_connector(mbs, joint, joint_items.parent_marker, joint_items.child_marker,
                                              limit_mode)
        mbs.variables["keep_alive"] = keep
    return items, joint_items, connector

"""Test helper: one segment hung from the ground by one of the model's joints."""

from __future__ import annotations

import numpy as np

from hbexu.assembly.formulation import formulation_named
from hbexu.bodies.exudyn_bodies import add_segment_body
from hbexu.bodies.pose import SegmentPose
from hbexu.connectors.penalty import PenaltyJointParameters
from hbexu.rotations import rotation_vector_to_matrix
from hbexu.units import STANDARD_GRAVITY_M_S2


def hang_segment(mbs, subject, joint_name, angle_rad=(0.0, 0.0, 0.0), angular_velocity_rad_s=(0.0, 0.0, 0.0),
                 gravity=True, limit_mode="symbolic", formulation="constraints"):
    """The child segment of ``joint_name`` on that joint, whose parent side is fixed to the ground, built as
    the formulation (or its name) builds the model's joints: an Exudyn joint constraint with its limit
    connector, or (``formulation="penalty"``) the penalty joint connector.

    Returns (body items, :class:`hbexu.assembly.formulation.JointItems`); for a penalty joint its ``joint``
    and ``limit`` are both the penalty connector.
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
    joint_items = formulation_named(formulation).add_body_joint(
        mbs, subject, joint, {joint.parent: ground, joint.child: items.body}, limit_mode, PenaltyJointParameters(), "")
    mbs.variables["keep_alive"] = joint_items.user_function
    return items, joint_items

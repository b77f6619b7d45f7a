"""Forward kinematics of the segment tree: segment poses from joint angles, floor placement, stature."""

from __future__ import annotations

from typing import Mapping

import numpy as np
from numpy.typing import ArrayLike

from hbexu.bodies.pose import SegmentPose
from hbexu.bodies.segments import SegmentParameters
from hbexu.joints.specs import JointSpec
from hbexu.rotations import rot_z, rotation_vector_to_matrix

ROOT_SEGMENT = "pelvis"


def pose_segments(joints: Mapping[str, JointSpec], joint_angles_rad: Mapping[str, ArrayLike],
                  root_position_m: ArrayLike = (0.0, 0.0, 0.0),
                  root_rotation: ArrayLike = np.eye(3)) -> dict[str, SegmentPose]:
    """Poses of all segments, the pelvis at the given root pose.

    ``joint_angles_rad`` maps joint names to rotation vectors (rad, joint frame) of the child relative
    to the parent; joints not given are at zero (standing).
    """
    poses = {ROOT_SEGMENT: SegmentPose(np.asarray(root_position_m, dtype=float), np.asarray(root_rotation, dtype=float))}
    pending = list(joints.values())
    while pending:
        progressed = False
        for joint in list(pending):
            if joint.parent not in poses:
                continue
            parent = poses[joint.parent]
            rotation = parent.rotation @ rotation_vector_to_matrix(joint_angles_rad.get(joint.name, np.zeros(3)))
            position = parent.point(joint.parent_position_m) - rotation @ joint.child_position_m
            poses[joint.child] = SegmentPose(position, rotation)
            pending.remove(joint)
            progressed = True
        if not progressed:
            raise ValueError(f"joints {[j.name for j in pending]} are not connected to the {ROOT_SEGMENT}")
    return poses


def ellipsoid_height_range_m(segment: SegmentParameters, pose: SegmentPose) -> tuple[float, float]:
    """Lowest and highest global z of the segment's contact ellipsoid, m."""
    centre_z = pose.point(segment.ellipsoid_centre_m)[2]
    half_height = float(np.linalg.norm(pose.rotation[2, :] * segment.ellipsoid_semi_axes_m))
    return centre_z - half_height, centre_z + half_height


def body_height_range_m(segments: Mapping[str, SegmentParameters],
                        poses: Mapping[str, SegmentPose]) -> tuple[float, float]:
    """Lowest and highest global z over all contact ellipsoids, m."""
    ranges = [ellipsoid_height_range_m(segments[name], pose) for name, pose in poses.items()]
    return min(r[0] for r in ranges), max(r[1] for r in ranges)


def place_on_floor(segments: Mapping[str, SegmentParameters], joints: Mapping[str, JointSpec],
                   joint_angles_rad: Mapping[str, ArrayLike], position_xy_m: ArrayLike = (0.0, 0.0),
                   heading_rad: float = 0.0, floor_z_m: float = 0.0) -> dict[str, SegmentPose]:
    """Segment poses with the lowest body point on the floor.

    The pelvis CG is placed above ``position_xy_m`` (global x, y, m); ``heading_rad`` turns the body
    about the global z axis (0: facing +x).
    """
    x, y = np.asarray(position_xy_m, dtype=float).reshape(2)
    poses = pose_segments(joints, joint_angles_rad, (x, y, 0.0), rot_z(heading_rad))
    lowest, _ = body_height_range_m(segments, poses)
    shift = np.array([0.0, 0.0, floor_z_m - lowest])
    return {name: SegmentPose(pose.position_m + shift, pose.rotation) for name, pose in poses.items()}


def standing_stature_m(segments: Mapping[str, SegmentParameters], joints: Mapping[str, JointSpec]) -> float:
    """Floor-to-vertex height of the standing posture (contact ellipsoids), m."""
    lowest, highest = body_height_range_m(segments, pose_segments(joints, {}))
    return highest - lowest

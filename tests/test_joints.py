"""Joints: kinds, placement, anatomical sign conventions, and the rotation measure."""

from __future__ import annotations

import numpy as np
import pytest

from hbexu import HbexuInputError, build_model, joint_angles_rad, standing
from hbexu.joints.specs import JOINT_NAMES, RevoluteJointSpec, SphericalJointSpec
from hbexu.kinematics import pose_segments
from hbexu.posture import named_posture
from hbexu.rotations import matrix_to_rotation_vector, rotation_vector_to_matrix


def test_fourteen_joints_revolute_at_knees_and_elbows(subject):
    assert len(subject.joints) == 14 and tuple(subject.joints) == JOINT_NAMES
    for name, joint in subject.joints.items():
        expected = RevoluteJointSpec if name.endswith(("knee", "elbow")) else SphericalJointSpec
        assert isinstance(joint, expected), name


def test_joint_centres_coincide_in_both_segments_when_assembled(mbs, subject):
    """Each joint is placed at the same global point from the parent and from the child frame."""
    posture = named_posture("walking_mid_stance", subject.joints)
    model = build_model(mbs, subject, posture)
    mbs.Assemble()
    from hbexu.assembly.state import segment_poses
    poses = segment_poses(mbs, model, "initial")
    for joint in subject.joints.values():
        from_parent = poses[joint.parent].point(joint.parent_position_m)
        from_child = poses[joint.child].point(joint.child_position_m)
        np.testing.assert_allclose(from_parent, from_child, atol=1e-12, err_msg=joint.name)


def _distal_point(subject, joint_name, motions):
    """Displacement of the child's distal direction (unit vector along the segment, away from the joint)."""
    posture = standing().with_joint_angles(subject.joints, {joint_name: motions})
    joint = subject.joints[joint_name]
    rotation = pose_segments(subject.joints, posture.joint_angles_rad)[joint.child].rotation
    along = np.array([0.0, 0.0, 1.0 if joint.child in ("abdomen", "thorax", "neck", "head") else -1.0])
    return rotation @ along - along


FORWARD, LEFT, UP = np.eye(3)


@pytest.mark.parametrize("joint, motion, direction", [
    ("lumbar", "flexion", FORWARD),
    ("waist", "extension", -FORWARD),
    ("head_neck", "flexion", FORWARD),
    ("lower_neck", "lateral_bending_right", -LEFT),
    ("right_hip", "flexion", FORWARD),
    ("left_hip", "flexion", FORWARD),
    ("right_hip", "abduction", -LEFT),
    ("left_hip", "abduction", LEFT),
    ("right_knee", "flexion", -FORWARD),
    ("left_knee", "flexion", -FORWARD),
    ("right_shoulder", "flexion", FORWARD),
    ("right_shoulder", "abduction", -LEFT),
    ("left_shoulder", "abduction", LEFT),
    ("right_elbow", "flexion", FORWARD),
    ("left_elbow", "flexion", FORWARD),
])
def test_anatomical_motions_move_the_child_the_right_way(subject, joint, motion, direction):
    displacement = _distal_point(subject, joint, {motion: np.radians(30)})
    assert displacement @ direction > 0.5 * np.linalg.norm(displacement), (joint, motion, displacement)


def test_ankle_plantarflexion_points_the_toes_down_and_inversion_turns_the_sole_inwards(subject):
    foot = subject.segments["right_foot"]
    for side, medial in (("right", LEFT), ("left", -LEFT)):
        angles = standing().with_joint_angles(subject.joints, {f"{side}_ankle": {"plantarflexion": 0.4}})
        rotation = pose_segments(subject.joints, angles.joint_angles_rad)[f"{side}_foot"].rotation
        toe = rotation @ np.array([foot.ellipsoid_semi_axes_m[0], 0, 0])
        assert toe[2] < -0.03
        angles = standing().with_joint_angles(subject.joints, {f"{side}_ankle": {"inversion": 0.4}})
        sole_normal = pose_segments(subject.joints, angles.joint_angles_rad)[f"{side}_foot"].rotation @ -UP
        assert sole_normal @ medial > 0.3


def test_hip_internal_rotation_turns_the_toes_inwards(subject):
    for side, medial in (("right", LEFT), ("left", -LEFT)):
        angles = standing().with_joint_angles(subject.joints, {f"{side}_hip": {"internal_rotation": 0.5}})
        rotation = pose_segments(subject.joints, angles.joint_angles_rad)[f"{side}_foot"].rotation
        assert (rotation @ FORWARD) @ medial > 0.4


def test_rotation_vector_measure_equals_single_axis_angles_and_its_own_inverse():
    rng = np.random.default_rng(7)
    for axis in range(3):
        for angle in (-2.9, -1.5, -0.2, 0.3, 2.0, 3.0):
            vector = np.zeros(3)
            vector[axis] = angle
            np.testing.assert_allclose(matrix_to_rotation_vector(rotation_vector_to_matrix(vector)), vector, atol=1e-12)
    for _ in range(100):
        vector = rng.uniform(-1, 1, 3)
        vector *= rng.uniform(0, 3.1) / np.linalg.norm(vector)
        np.testing.assert_allclose(matrix_to_rotation_vector(rotation_vector_to_matrix(vector)), vector, atol=1e-10)


def test_ranges_keep_the_measure_away_from_its_singularity(subject):
    """The rotation vector is singular at 180 deg; every limit plus its transition stays below."""
    for joint in subject.joints.values():
        for limit in joint.limits:
            assert max(-limit.lower_rad, limit.upper_rad) + limit.transition_rad < np.pi - np.radians(4.9)


def test_exudyn_joint_angles_equal_the_posture(mbs, subject):
    """The angle read back from the assembled Exudyn bodies is the posture's rotation vector."""
    posture = standing().with_joint_angles(subject.joints, {
        "right_hip": {"flexion": 0.6, "abduction": 0.2, "internal_rotation": 0.1},
        "left_shoulder": {"abduction": 1.2, "flexion": 0.4},
        "right_knee": {"flexion": 1.1}, "waist": {"axial_rotation_left": 0.2}})
    model = build_model(mbs, subject, posture)
    mbs.Assemble()
    measured = joint_angles_rad(mbs, model, "initial")
    for name in JOINT_NAMES:
        np.testing.assert_allclose(measured[name], posture.angle(name), atol=1e-12, err_msg=name)


def test_posture_errors_name_the_bad_value(subject):
    with pytest.raises(HbexuInputError, match="unknown joint 'right_wrist'"):
        standing().with_joint_angles(subject.joints, {"right_wrist": {"flexion": 0.1}})
    with pytest.raises(HbexuInputError, match="unknown motion 'abduction'.*'hyperextension', 'flexion'"):
        standing().with_joint_angles(subject.joints, {"right_knee": {"abduction": 0.1}})
    with pytest.raises(HbexuInputError, match="unknown posture 'sitting'"):
        named_posture("sitting", subject.joints)


def test_the_rotation_vector_of_a_stack_of_matrices_at_every_angle():
    """hbexu's own (numpy) conversion against the closed form: stacks of random rotations from 0 to just below
    pi (a vector and its rotation matrix by Rodrigues' formula), the identity and tiny angles."""
    rng = np.random.default_rng(3)
    axes = rng.normal(size=(2000, 3))
    axes /= np.linalg.norm(axes, axis=1)[:, None]
    angles = np.concatenate([rng.uniform(0, np.pi - 1e-6, 1990), [0.0, 1e-12, 1e-9, 1e-6, 1e-3, np.pi - 1e-9,
                                                                 np.pi - 1e-7, 2.0, 2.5, 3.0]])
    vectors = axes * angles[:, None]
    k = np.zeros((len(vectors), 3, 3))
    k[:, 0, 1], k[:, 0, 2], k[:, 1, 2] = -axes[:, 2], axes[:, 1], -axes[:, 0]
    k -= k.transpose(0, 2, 1)
    matrices = np.eye(3) + np.sin(angles)[:, None, None] * k + (1 - np.cos(angles))[:, None, None] * (k @ k)
    got = matrix_to_rotation_vector(matrices)
    assert got.shape == (2000, 3)
    np.testing.assert_allclose(got, vectors, atol=1e-9)
    np.testing.assert_allclose(matrix_to_rotation_vector(matrices[5]), vectors[5], atol=1e-12)


def test_rotation_matrices_of_rotation_vectors_and_euler_parameters_equal_scipys():
    """hbexu's numpy Rodrigues formula and Euler-parameter matrix against scipy's Rotation (the reference
    implementation), at zero, tiny, moderate, near-pi and beyond-pi angles; single vectors keep their shape."""
    from scipy.spatial.transform import Rotation

    from hbexu.rotations import euler_parameters_to_matrix

    rng = np.random.default_rng(11)
    axes = rng.normal(size=(600, 3))
    axes /= np.linalg.norm(axes, axis=1)[:, None]
    angles = np.concatenate([[0.0, 1e-300, 1e-12, 1e-8, np.pi - 1e-9, np.pi, 4.0, 12.0], rng.uniform(0, np.pi, 592)])
    vectors = axes * angles[:, None]
    got = rotation_vector_to_matrix(vectors)
    np.testing.assert_allclose(got, Rotation.from_rotvec(vectors).as_matrix(), rtol=0, atol=5e-15)
    np.testing.assert_allclose(got @ got.transpose(0, 2, 1), np.broadcast_to(np.eye(3), got.shape), atol=5e-15)
    assert rotation_vector_to_matrix(vectors[9]).shape == (3, 3)
    np.testing.assert_array_equal(rotation_vector_to_matrix(np.zeros(3)), np.eye(3))
    parameters = rng.normal(size=(600, 4)) * rng.uniform(0.1, 10, (600, 1))  # not normalised
    expected = Rotation.from_quat(np.column_stack([parameters[:, 1:], parameters[:, 0]])).as_matrix()
    np.testing.assert_allclose(euler_parameters_to_matrix(parameters), expected, rtol=0, atol=5e-15)

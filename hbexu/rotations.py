"""Rotation matrices used across the package (right-handed, active, radians)."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray


def rot_x(angle_rad: float) -> NDArray[np.float64]:
    """Rotation matrix about x by ``angle_rad``, shape (3, 3)."""
    c, s = np.cos(angle_rad), np.sin(angle_rad)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def rot_y(angle_rad: float) -> NDArray[np.float64]:
    """Rotation matrix about y by ``angle_rad``, shape (3, 3)."""
    c, s = np.cos(angle_rad), np.sin(angle_rad)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def rot_z(angle_rad: float) -> NDArray[np.float64]:
    """Rotation matrix about z by ``angle_rad``, shape (3, 3)."""
    c, s = np.cos(angle_rad), np.sin(angle_rad)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def yaw_pitch_roll(yaw_rad: float, pitch_rad: float, roll_rad: float) -> NDArray[np.float64]:
    """Rotation by yaw about z, then pitch about the new y, then roll about the new x."""
    return rot_z(yaw_rad) @ rot_y(pitch_rad) @ rot_x(roll_rad)


def rotation_vector_to_matrix(rotation_vector_rad: ArrayLike) -> NDArray[np.float64]:
    """Rotation matrix of a rotation vector (unit axis times angle, rad), shape (3, 3)."""
    from scipy.spatial.transform import Rotation  # scipy's import costs 0.3 s: only when needed

    return Rotation.from_rotvec(np.array(rotation_vector_rad, dtype=float)).as_matrix()  # scipy needs a writable copy


def matrix_to_rotation_vector(rotation: ArrayLike) -> NDArray[np.float64]:
    """Rotation vector (axis times angle, rad, |angle| <= pi) of a rotation matrix (3, 3) -> (3,),
    or of a stack of them (n, 3, 3) -> (n, 3)."""
    from scipy.spatial.transform import Rotation

    return Rotation.from_matrix(np.array(rotation, dtype=float)).as_rotvec()


def halfway_rotation(first: ArrayLike, second: ArrayLike) -> NDArray[np.float64]:
    """The rotation halfway between ``first`` and ``second`` (the mid-frame: ``first`` turned by half the
    relative rotation ``first^T second`` about its axis); stacks (n, 3, 3) -> (n, 3, 3)."""
    a = np.asarray(first, dtype=float)
    relative = np.einsum("...ji,...jk->...ik", a, np.asarray(second, dtype=float))
    return np.einsum("...ij,...jk->...ik", a, rotation_vector_to_matrix(0.5 * matrix_to_rotation_vector(relative)))

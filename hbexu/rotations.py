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
    """Rotation matrix of a rotation vector (unit axis times angle, rad): (3,) -> (3, 3), or a stack (n, 3) ->
    (n, 3, 3).

    Rodrigues' formula R = cos(t) I + sin(t) [k]x + (1 - cos(t)) k k^T with t = |v|, k = v / t (R = I at
    t = 0), in numpy (scipy's Rotation would import scipy.spatial, 0.2 s; the tests compare the two)."""
    v = np.asarray(rotation_vector_rad, dtype=float)
    stack = v.reshape(-1, 3)
    angle = np.sqrt(np.einsum("ni,ni->n", stack, stack))
    axis = stack / np.where(angle > 0.0, angle, 1.0)[:, None]
    cos, sin = np.cos(angle), np.sin(angle)
    matrix = axis[:, :, None] * ((1.0 - cos)[:, None] * axis)[:, None, :]
    x, y, z = (sin[:, None] * axis).T
    for i in range(3):
        matrix[:, i, i] += cos
    matrix[:, 0, 1] -= z
    matrix[:, 1, 0] += z
    matrix[:, 0, 2] += y
    matrix[:, 2, 0] -= y
    matrix[:, 1, 2] -= x
    matrix[:, 2, 1] += x
    return matrix.reshape(v.shape[:-1] + (3, 3))


def euler_parameters_to_matrix(parameters: ArrayLike, normalised: bool = False) -> NDArray[np.float64]:
    """Rotation matrices of Euler parameters (e0 the scalar part; normalised here unless ``normalised`` says they
    are): (n, 4) -> (n, 3, 3)."""
    e = np.asarray(parameters, dtype=float)
    e0, e1, e2, e3 = (e if normalised else e / np.linalg.norm(e, axis=-1, keepdims=True)).T
    return np.stack([
        np.stack([e0 * e0 + e1 * e1 - e2 * e2 - e3 * e3, 2 * (e1 * e2 - e0 * e3), 2 * (e1 * e3 + e0 * e2)], -1),
        np.stack([2 * (e1 * e2 + e0 * e3), e0 * e0 - e1 * e1 + e2 * e2 - e3 * e3, 2 * (e2 * e3 - e0 * e1)], -1),
        np.stack([2 * (e1 * e3 - e0 * e2), 2 * (e2 * e3 + e0 * e1), e0 * e0 - e1 * e1 - e2 * e2 + e3 * e3], -1)], -2)


def matrix_to_rotation_vector(rotation: ArrayLike) -> NDArray[np.float64]:
    """Rotation vector (axis times angle, rad, |angle| <= pi) of a rotation matrix (3, 3) -> (3,),
    or of a stack of them (n, 3, 3) -> (n, 3).

    Through the unit quaternion by Shepperd's method (the largest of its four components computed first, so
    that no division is by a small number) and ``angle = 2 atan2(|v|, w)``: accurate at every angle, up to pi."""
    r = np.asarray(rotation, dtype=float)
    m = r.reshape(-1, 3, 3)
    d0, d1, d2 = m[:, 0, 0], m[:, 1, 1], m[:, 2, 2]
    trace = d0 + d1 + d2
    # 4 w^2, 4 x^2, 4 y^2, 4 z^2 (the largest is at least 1) and the other products of two components, times 4:
    # w x, w y, w z from the skew part, x y, x z, y z from the symmetric part
    big = (1.0 + trace, 1.0 + d0 - d1 - d2, 1.0 - d0 + d1 - d2, 1.0 - d0 - d1 + d2)
    wx, wy, wz = m[:, 2, 1] - m[:, 1, 2], m[:, 0, 2] - m[:, 2, 0], m[:, 1, 0] - m[:, 0, 1]
    xy, xz, yz = m[:, 0, 1] + m[:, 1, 0], m[:, 0, 2] + m[:, 2, 0], m[:, 1, 2] + m[:, 2, 1]
    # row k holds 4 q_k (w, x, y, z); divided by s = 4 q_k it is the quaternion (its own entry is 0.25 s)
    products = ((big[0], wx, wy, wz), (wx, big[1], xy, xz), (wy, xy, big[2], yz), (wz, xz, yz, big[3]))
    choice = np.argmax(np.stack([trace, d0, d1, d2]), axis=0)  # the largest of the four
    q = np.empty((len(m), 4))
    for k, row in enumerate(products):  # each sample from its own row, the rows gathered, not stacked
        rows = np.flatnonzero(choice == k)
        if len(rows):
            s = 2.0 * np.sqrt(big[k][rows])
            for j, product in enumerate(row):
                q[rows, j] = 0.25 * s if j == k else product[rows] / s
    q[q[:, 0] < 0] *= -1.0  # w >= 0: the angle is at most pi
    v = q[:, 1:]
    norm = np.linalg.norm(v, axis=1)
    angle = 2.0 * np.arctan2(norm, q[:, 0])
    # angle / sin(angle / 2) (the factor from v to the rotation vector), its series near 0
    small = norm < 1e-8
    factor = np.where(small, 2.0 / np.where(small, q[:, 0], 1.0), angle / np.where(small, 1.0, norm))
    return (factor[:, None] * v).reshape(r.shape[:-2] + (3,))

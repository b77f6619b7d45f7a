"""SAE J211 / ISO 6487 frames and signs of body channels.

A segment's SAE J211 frame (SAE J211-1, SAE J1733): origin as the segment's, x forward, y to the subject's
right, z down, fixed to the segment (it rotates with it). hbexu's segment frames are x forward, y to the left,
z up (:mod:`hbexu.bodies.segments`): the J211 frame is the segment frame turned 180 deg about x, so a vector's
J211 components are ``diag(1, -1, -1) R^T v`` for the segment rotation ``R`` (segment frame to global).

Two accelerations are told apart:

- *kinematic*: the second derivative of the point's position (no gravity), as the paper's head CG acceleration
  and as HIC is computed from;
- *accelerometer*: what an accelerometer fixed there reads, the specific force ``a - g``; at rest it reads
  1 g upwards, -9.80665 m/s^2 along the J211 z axis of an upright segment.

Load-cell signs (SAE J211-1): a load cell reads positive when the body is cut below it and positive loads act
on the bottom face of the part above, i.e. it reads the load the part below exerts on the part above, in the
J211 axes of the part it sits in: upper-neck tension is +Fz, a flexion moment +My.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from hbexu.rotation_stacks import rotate

#: hbexu segment frame (x forward, y left, z up) to the SAE J211 frame (x forward, y right, z down)
SEGMENT_TO_J211: NDArray[np.float64] = np.diag([1.0, -1.0, -1.0])
SEGMENT_TO_J211.setflags(write=False)


def to_j211(vectors_global: ArrayLike, rotations: ArrayLike) -> NDArray[np.float64]:
    """Global vectors (n, 3) in the J211 frame of a segment with rotations (n, 3, 3) (segment to global)."""
    return local_to_j211(rotate(rotations, vectors_global, transpose=True))  # R^T v, then the signs


def local_to_j211(vectors_local: ArrayLike) -> NDArray[np.float64]:
    """Vectors (n, 3) in an hbexu segment frame, in that segment's J211 frame."""
    return np.asarray(vectors_local, dtype=float) @ SEGMENT_TO_J211.T


def accelerometer_j211(acceleration_global: ArrayLike, gravity_global: ArrayLike,
                       rotations: ArrayLike) -> NDArray[np.float64]:
    """What an accelerometer reads in a segment's J211 frame: the specific force ``a - g`` (m/s^2, (n, 3)) of
    the kinematic acceleration ``a`` (global, (n, 3)) with gravity ``g`` (global, (3,))."""
    return to_j211(np.asarray(acceleration_global, dtype=float) - np.asarray(gravity_global, dtype=float), rotations)

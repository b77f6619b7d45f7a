"""The pose of a segment frame in the global frame: what forward kinematics (:mod:`hbexu.kinematics`) gives
and what a rigid body is placed at (:mod:`hbexu.bodies.exudyn_bodies`)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray


@dataclass(frozen=True)
class SegmentPose:
    """Pose of a segment frame in the global frame.

    Attributes
    ----------
    position_m : (3,) float
        Global position of the segment CG (the frame origin), m.
    rotation : (3, 3) float
        Rotation matrix from the segment frame to the global frame.
    """

    position_m: NDArray[np.float64]
    rotation: NDArray[np.float64]

    def point(self, local_m: ArrayLike) -> NDArray[np.float64]:
        """Global position of a point given in the segment frame, m."""
        return self.position_m + self.rotation @ np.asarray(local_m, dtype=float)

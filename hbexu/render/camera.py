"""Camera views (front, side, iso, top) and fitting a scene's bounding box into the image.

A view is a rotation whose rows are the image's right, up and towards-the-viewer directions in the global
frame (x forward of the standing subject, y to its left, z up). The projection is orthographic.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

from hbexu.errors import HbexuInputError
from hbexu.rotations import matrix_to_rotation_vector

VIEW_NAMES: tuple[str, ...] = ("front", "side", "iso", "top")
#: how the cameras of a series of stills frame them (:mod:`hbexu.render.key_frames`): one fixed camera for
#: all, or each following the body at one shared image scale
FRAMINGS: tuple[str, ...] = ("fixed", "follow")
ISO_AZIMUTH_DEG = -35.0
ISO_ELEVATION_DEG = 20.0


def _camera_rows(towards_viewer: ArrayLike, up_hint: ArrayLike = (0.0, 0.0, 1.0)) -> NDArray[np.float64]:
    back = np.asarray(towards_viewer, dtype=float)
    back = back / np.linalg.norm(back)
    right = np.cross(np.asarray(up_hint, dtype=float), back)
    right = right / np.linalg.norm(right)
    up = np.cross(back, right)
    return np.vstack([right, up, back])


def view_rotation(view: str, viewer_side_y: float = -1.0) -> NDArray[np.float64]:
    """Rotation of a named view: rows = image right, image up, towards the viewer (global frame), (3, 3).

    front: the viewer faces the subject (subject's left on the image's right); side: seen from the subject's
    right, facing right in the image; iso: from the front right and above; top: from above, forward up.
    ``viewer_side_y`` (-1 or +1) is the side of the global x-z plane the side and iso viewers stand on:
    -1 (default) is the standing subject's right as above, +1 its left (the side view then faces left).
    """
    if viewer_side_y not in (-1.0, 1.0):
        raise HbexuInputError(f"viewer_side_y must be -1 or +1, got {viewer_side_y!r}")
    if view == "front":
        return _camera_rows((1.0, 0.0, 0.0))
    if view == "side":
        return _camera_rows((0.0, viewer_side_y, 0.0))
    if view == "iso":
        azimuth, elevation = np.radians(ISO_AZIMUTH_DEG), np.radians(ISO_ELEVATION_DEG)
        return _camera_rows((np.cos(azimuth) * np.cos(elevation), -viewer_side_y * np.sin(azimuth) *
                             np.cos(elevation), np.sin(elevation)))
    if view == "top":
        return _camera_rows((0.0, 0.0, 1.0), up_hint=(1.0, 0.0, 0.0))
    raise HbexuInputError(f"unknown view {view!r}; allowed: {list(VIEW_NAMES)}")


@dataclass(frozen=True)
class Camera:
    """An orthographic camera for Exudyn's ``SC.renderer.SetModelView``.

    Attributes
    ----------
    view : str
        View name.
    rotation : (3, 3) float
        Rows: image right, image up, towards the viewer, global frame.
    centre_m : (3,) float
        Global point shown at the image centre, m.
    half_height_m : float
        Half the visible height of the scene (Exudyn's ``zoom``), m.
    """

    view: str
    rotation: NDArray[np.float64] = field(repr=False)
    centre_m: NDArray[np.float64]
    half_height_m: float

    def rotation_vector(self) -> list[float]:
        """The rotation as a rotation vector (axis times angle, rad), as ``SetModelView`` takes it."""
        return [float(v) for v in matrix_to_rotation_vector(self.rotation)]

    def screen_centre(self) -> list[float]:
        """The centre as Exudyn's ``centerPoint`` takes it: image-plane coordinates (right, up, 0), m."""
        local = self.rotation @ self.centre_m
        return [float(local[0]), float(local[1]), 0.0]

    def pixel(self, points_m: ArrayLike, width: int, height: int) -> NDArray[np.float64]:
        """Image coordinates (column, row from the top) of global points, pixels, shape (N, 2)."""
        local = (np.asarray(points_m, dtype=float).reshape(-1, 3) - self.centre_m) @ self.rotation.T
        scale = height / (2.0 * self.half_height_m)
        return np.column_stack([width / 2.0 + local[:, 0] * scale, height / 2.0 - local[:, 1] * scale])


def fit_camera(view: str, points_m: ArrayLike, width: int, height: int, margin: float = 0.08, *,
               viewer_side_y: float = -1.0, min_half_height_m: float = 0.0) -> Camera:
    """A camera of ``view`` that shows all ``points_m`` (N, 3), global, m, with a relative ``margin``.

    ``viewer_side_y`` chooses the side of the side and iso viewers (see :func:`view_rotation`);
    ``min_half_height_m`` (m) keeps the view from closing in further (a body seen from above).
    """
    rotation = view_rotation(view, viewer_side_y)
    points = np.asarray(points_m, dtype=float).reshape(-1, 3)
    if points.shape[0] == 0 or not np.all(np.isfinite(points)):
        raise HbexuInputError("fit_camera needs finite points")
    local = points @ rotation.T
    low, high = local.min(axis=0), local.max(axis=0)
    centre_local = 0.5 * (low + high)
    span = np.maximum(high - low, 1e-3)
    aspect = width / height
    half_height = max(0.5 * max(span[1], span[0] / aspect) * (1.0 + 2.0 * margin), min_half_height_m)
    centre = rotation.T @ centre_local
    return Camera(view, rotation, centre, float(half_height))

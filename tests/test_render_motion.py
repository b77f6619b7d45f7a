"""Stored motions: the poses.npz format, and frame sequences plus animations rendered from it."""

from __future__ import annotations

import numpy as np
import pytest
from PIL import Image

from hbexu.errors import HbexuInputError
from hbexu.kinematics import place_on_floor
from hbexu.render.motion import load_motion, motion_from_poses, save_motion
from render_checks import without_overlays
from hbexu.bodies.pose import SegmentPose
from hbexu.render.scene import render_motion
from hbexu.rotations import rot_y


def tipping_motion(subject, count=8):
    """The standing body tipping forward about its toes by up to 60 deg (a rigid-body motion)."""
    standing = place_on_floor(subject.segments, subject.joints, {})
    pivot = np.array([0.19, 0.0, 0.0])
    samples = []
    for angle in np.linspace(0.0, np.radians(60.0), count):
        rotation = rot_y(angle)
        samples.append({n: SegmentPose(pivot + rotation @ (p.position_m - pivot), rotation @ p.rotation)
                        for n, p in standing.items()})
    return motion_from_poses(np.linspace(0.0, 0.35, count), samples, stature_m=subject.stature_m,
                             mass_kg=subject.mass_kg)


def test_poses_file_round_trip(tmp_path, subject):
    motion = tipping_motion(subject)
    path = save_motion(tmp_path / "poses.npz", motion)
    loaded = load_motion(tmp_path)  # a result folder holding poses.npz
    assert np.array_equal(loaded.time_s, motion.time_s)
    for name in motion.positions_m:
        assert np.array_equal(loaded.positions_m[name], motion.positions_m[name])
        assert np.array_equal(loaded.rotations[name], motion.rotations[name])
    assert loaded.stature_m == pytest.approx(subject.stature_m)
    with np.load(path) as data:
        assert data["head_rotation"].shape == (8, 3, 3) and data["pelvis_position_m"].shape == (8, 3)


def test_bad_poses_files_are_rejected(tmp_path, subject):
    motion = tipping_motion(subject, 3)
    arrays = {"time_s": motion.time_s}
    for name in motion.positions_m:
        arrays[f"{name}_position_m"] = motion.positions_m[name]
        arrays[f"{name}_rotation"] = motion.rotations[name]
    np.savez(tmp_path / "a.npz", **{k: v for k, v in arrays.items() if k != "head_rotation"})
    with pytest.raises(HbexuInputError, match="missing array.*head_rotation"):
        load_motion(tmp_path / "a.npz")
    np.savez(tmp_path / "b.npz", **{**arrays, "head_rotation": 2.0 * arrays["head_rotation"]})
    with pytest.raises(HbexuInputError, match="'head'.*orthonormal"):
        load_motion(tmp_path / "b.npz")
    np.savez(tmp_path / "c.npz", **{**arrays, "time_s": arrays["time_s"][::-1]})
    with pytest.raises(HbexuInputError, match="strictly increasing"):
        load_motion(tmp_path / "c.npz")
    with pytest.raises(HbexuInputError, match="no motion file"):
        load_motion(tmp_path / "missing")


def test_motion_frames_and_gif(tmp_path, subject):
    motion = tipping_motion(subject, 12)
    result = render_motion(motion, tmp_path, view="side", width=240, height=180, max_frames=6, backend="raytracer")
    frames = [p for p in result.paths if p.suffix == ".png"]
    assert [p.name for p in frames] == [f"frame_{i:04d}.png" for i in range(6)]
    assert result.animations[0].name == "motion.gif"
    with Image.open(result.animations[0]) as gif:
        assert gif.n_frames == 6
    images = [np.asarray(Image.open(p).convert("RGB"), dtype=float) for p in frames]
    assert all(image.std() > 15.0 for image in images)
    # the body tips forward (to the right in the side view): the dark/saturated pixels move right and down
    centroids = []
    for image in images:
        mask = without_overlays(((image.max(axis=2) - image.min(axis=2)) > 40.0) | (image.max(axis=2) < 150.0))
        rows, cols = np.nonzero(mask)
        centroids.append((rows.mean(), cols.mean()))
    assert centroids[-1][1] > centroids[0][1] + 20 and centroids[-1][0] > centroids[0][0] + 10, centroids
    assert result.seconds_per_image < 2.0

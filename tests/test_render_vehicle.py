"""Motions with a van: the van track in poses.npz, the van drawn and moving in the frames, key-frame stills."""

from __future__ import annotations

import json

import numpy as np
import pytest
from PIL import Image

from hbexu.bodies.pose import SegmentPose
from hbexu.cli import main
from hbexu.errors import HbexuInputError
from hbexu.geometry.vehicle_graphics import VehiclePalette
from hbexu.kinematics import place_on_floor
from hbexu.render.key_frames import key_frame_name, render_key_frames
from hbexu.render.motion import load_motion, motion_from_poses, save_motion
from hbexu.render.scene import render_motion
from hbexu.rotations import rot_z
from render_checks import without_overlays

WIDTH, HEIGHT = 240, 180


def approach_motion(subject, count=6):
    """The standing body facing +y (struck on its left, as in the pedestrian-van case) and a van driving
    from 1.4 m to 0.25 m short of it along +x over 0.1 s."""
    heading = rot_z(np.pi / 2)
    standing = place_on_floor(subject.segments, subject.joints, {})
    pose = {n: SegmentPose(heading @ p.position_m, heading @ p.rotation) for n, p in standing.items()}
    van = np.column_stack([np.linspace(-1.4, -0.25, count), np.zeros(count), np.zeros(count)])
    return motion_from_poses(np.linspace(0.0, 0.1, count), [pose] * count, stature_m=subject.stature_m,
                             mass_kg=subject.mass_kg, vehicle_position_m=van)


def read(path):
    return np.asarray(Image.open(path).convert("RGB"), dtype=float)


def van_paint_mask(image):
    """Pixels of the van's paint (red: the default VehiclePalette), lit or in shade."""
    r, g, b = image[..., 0], image[..., 1], image[..., 2]
    return without_overlays((r > 110.0) & (r > 2.2 * g) & (r > 2.2 * b))


def skin_mask(image):
    r, g, b = image[..., 0], image[..., 1], image[..., 2]
    return without_overlays((r > 170.0) & (g > 120.0) & (r - b > 40.0) & (r - g > 20.0) & (g - b > 10.0))


def test_van_track_round_trips_through_poses_file(tmp_path, subject):
    motion = approach_motion(subject)
    save_motion(tmp_path / "poses.npz", motion)
    loaded = load_motion(tmp_path)
    assert loaded.has_vehicle and not motion_from_poses([0.0], [motion.poses(0)]).has_vehicle
    assert np.array_equal(loaded.vehicle_position_m, motion.vehicle_position_m)
    assert not loaded.vehicle_position_m.flags.writeable


@pytest.mark.parametrize("change, message", [
    (lambda van: van[:, :2], r"vehicle_position_m must have shape \(6, 3\).*got \(6, 2\)"),
    (lambda van: van[:-1], r"vehicle_position_m must have shape \(6, 3\).*got \(5, 3\)"),
    (lambda van: np.where(np.arange(6)[:, None] == 4, np.nan, van), r"vehicle_position_m must be finite.*sample 4"),
])
def test_malformed_van_tracks_are_rejected(tmp_path, subject, change, message):
    path = save_motion(tmp_path / "poses.npz", approach_motion(subject))
    with np.load(path) as data:
        arrays = {k: data[k] for k in data.files}
    arrays["vehicle_position_m"] = change(arrays["vehicle_position_m"])
    np.savez(tmp_path / "bad.npz", **arrays)
    with pytest.raises(HbexuInputError, match=message):
        load_motion(tmp_path / "bad.npz")


def test_unknown_arrays_are_still_rejected(tmp_path, subject):
    path = save_motion(tmp_path / "poses.npz", approach_motion(subject))
    with np.load(path) as data:
        arrays = {k: data[k] for k in data.files}
    np.savez(tmp_path / "bad.npz", **arrays, truck_position_m=arrays["vehicle_position_m"])
    with pytest.raises(HbexuInputError, match=r"unknown array\(s\) \['truck_position_m'\]"):
        load_motion(tmp_path / "bad.npz")


def test_van_is_drawn_and_drives_towards_the_body(tmp_path, subject):
    motion = approach_motion(subject)
    result = render_motion(motion, tmp_path, view="side", width=WIDTH, height=HEIGHT, max_frames=6,
                           backend="raytracer", mp4=False)
    frames = [p for p in result.paths if p.suffix == ".png"]
    assert len(frames) == 6
    images = [read(p) for p in frames]
    masks = [van_paint_mask(image) for image in images]
    for number, (image, mask) in enumerate(zip(images, masks)):
        assert mask.mean() > 0.05, f"frame {number}: van paint covers only {mask.mean():.1%} of the image"
        assert skin_mask(image).sum() > 20, f"frame {number}: no skin pixels, the body is not visible"
    # seen from +y (the side the body faces) the direction of travel +x runs to the image's left
    info = json.loads((tmp_path / "render_info.json").read_text())
    assert info["vehicle"] == "flat_front_van" and info["viewer_side_y"] == 1.0
    columns = [np.nonzero(mask)[1] for mask in masks]
    fronts = [cols.min() for cols in columns]
    # 1.15 m of travel in a scene about 4 m wide
    assert fronts[0] - fronts[-1] > 0.15 * WIDTH, f"van front columns {fronts}: the van does not drive left"
    assert all(a >= b for a, b in zip(fronts, fronts[1:])), fronts
    # the body does not move: its skin pixels stay put
    skin_columns = [np.nonzero(skin_mask(image))[1].mean() for image in images]
    assert max(skin_columns) - min(skin_columns) < 2.0, skin_columns


def test_van_colours_follow_the_palette(tmp_path, subject):
    green = VehiclePalette(paint=(0.1, 0.7, 0.2, 1.0))
    result = render_motion(approach_motion(subject, 2), tmp_path, view="iso", width=WIDTH, height=HEIGHT,
                           backend="raytracer", gif=False, mp4=False, vehicle_palette=green)
    image = read(result.paths[-1])
    assert van_paint_mask(image).mean() < 0.002
    r, g, b = image[..., 0], image[..., 1], image[..., 2]
    assert ((g > 1.8 * r) & (g > 1.8 * b) & (g > 80)).mean() > 0.05
    # the windscreen (bluish grey glass) faces this view
    assert ((b - r > 25.0) & (b - r < 90.0) & (g > r) & (b > 110.0)).mean() > 0.01


def test_motion_without_van_shows_no_van(tmp_path, subject):
    motion = approach_motion(subject, 2)
    plain = motion_from_poses(motion.time_s, [motion.poses(0), motion.poses(1)])
    result = render_motion(plain, tmp_path, view="side", width=WIDTH, height=HEIGHT, backend="raytracer",
                           gif=False, mp4=False)
    image = read(result.paths[0])
    assert van_paint_mask(image).mean() < 0.002
    assert json.loads((tmp_path / "render_info.json").read_text())["viewer_side_y"] == -1.0


def test_key_frames_show_the_pose_at_their_time(tmp_path, subject):
    motion = approach_motion(subject)  # samples every 0.02 s
    paths = render_key_frames(motion, tmp_path, times_s=[0.0, 0.041, 0.1], view="side", width=WIDTH,
                              height=HEIGHT, backend="raytracer")
    assert [p.name for p in paths] == ["key_t0.0000s_side.png", "key_t0.0410s_side.png", "key_t0.1000s_side.png"]
    assert all(p.is_file() for p in paths)
    info = json.loads((tmp_path / "key_frames.json").read_text())
    assert info["shown_times_s"] == pytest.approx([0.0, 0.041, 0.1])
    first, last = (van_paint_mask(read(p)) for p in (paths[0], paths[-1]))
    assert first.mean() > 0.05 and last.mean() > 0.05
    assert key_frame_name(0.0842, "iso") == "key_t0.0842s_iso.png"
    # between two stored samples the van is between its two stored positions (interpolated, not the nearest)
    between = motion.at_times([0.041]).vehicle_position_m[0, 0]
    assert motion.vehicle_position_m[2, 0] < between < motion.vehicle_position_m[3, 0]
    assert between == pytest.approx(np.interp(0.041, motion.time_s, motion.vehicle_position_m[:, 0]))
    # one fixed camera: the van drives towards the body (to the left, seen from +y) from still to still
    assert np.nonzero(last)[1].min() < np.nonzero(first)[1].min() - 0.15 * WIDTH


def test_followed_key_frames_keep_the_van_in_place(tmp_path, subject):
    paths = render_key_frames(approach_motion(subject), tmp_path, times_s=[0.0, 0.1], view="side", width=WIDTH,
                              height=HEIGHT, backend="raytracer", framing="follow")
    first, last = (van_paint_mask(read(p)) for p in paths)
    # each still is centred on its instant; the body-van gap closes, so the van front moves little
    assert abs(np.nonzero(last)[1].min() - np.nonzero(first)[1].min()) < 0.15 * WIDTH
    with pytest.raises(HbexuInputError, match="framing must be one of"):
        render_key_frames(approach_motion(subject), tmp_path, times_s=[0.0], framing="zoom", backend="raytracer")


def test_key_frames_reject_times_outside_the_motion_and_repeats(tmp_path, subject):
    motion = approach_motion(subject)
    with pytest.raises(HbexuInputError, match=r"\[0\.5\] s outside the motion"):
        render_key_frames(motion, tmp_path, times_s=[0.0, 0.5], backend="raytracer")
    with pytest.raises(HbexuInputError, match="same image more than once"):
        render_key_frames(motion, tmp_path, times_s=[0.04, 0.04], backend="raytracer")
    with pytest.raises(HbexuInputError, match="unknown view .back.; allowed"):
        render_key_frames(motion, tmp_path, times_s=[0.0], view="back", backend="raytracer")


def test_simulated_result_renders_key_frames_from_the_command_line(tmp_path, capsys):
    run = tmp_path / "run"
    assert main(["simulate", "pedestrian-van", "--end-time", "0.05", "--quiet", "--out", str(run)]) == 0
    motion = load_motion(run)
    assert motion.has_vehicle and motion.vehicle_position_m.shape == (motion.frame_count, 3)
    # the van drives in +x and stays on its line
    assert motion.vehicle_position_m[-1, 0] > motion.vehicle_position_m[0, 0] + 0.3
    assert np.abs(motion.vehicle_position_m[:, 1:]).max() < 1e-3
    out = tmp_path / "keys"
    assert main(["render", "--out", str(out), "--motion", str(run), "--at", "0", "0.03", "--view", "all",
                 "--width", "160", "--height", "120", "--backend", "raytracer"]) == 0
    names = sorted(p.name for p in out.glob("*.png"))
    # times from first vehicle contact: 0 is a stored pose (T0), not the first sample after it
    assert names == sorted(f"key_t{t}s_{v}.png" for t in ("0.0000", "0.0300") for v in ("front", "side", "iso", "top"))
    assert motion.time_s[0] < 0.0 and 0.0 in motion.time_s
    assert "wrote" in capsys.readouterr().out

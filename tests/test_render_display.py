"""Virtual X displays, camera fitting and the ``hbexu render`` command."""

from __future__ import annotations

import argparse
import os

import numpy as np
import pytest

from hbexu.bodies.pose import SegmentPose
from hbexu.errors import HbexuInputError
from hbexu.kinematics import place_on_floor
from hbexu.render import renderer as renderer_module
from hbexu.render.camera import VIEW_NAMES, Camera, fit_camera, view_rotation
from hbexu.render.command import add_render_command
from hbexu.render.display import VirtualDisplay, display_answers, probe_display, red_box_container, xvfb_path
from hbexu.render.motion import motion_from_poses, save_motion
from hbexu.render.renderer import OffscreenRenderer, RenderSettings


def test_display_probe_of_absent_displays():
    assert not display_answers(None)
    assert not display_answers("")
    assert not display_answers(":987")
    assert not display_answers("not a display")


@pytest.mark.skipif(xvfb_path() is None, reason="Xvfb is not installed (scripts/setup.sh installs it)")
def test_virtual_display_starts_answers_and_stops(monkeypatch):
    monkeypatch.setenv("DISPLAY", ":986")
    with VirtualDisplay(width=640, height=480) as display:
        assert os.environ["DISPLAY"] == display.display != ":986"
        assert display_answers(display.display)
    assert not display_answers(display.display)
    assert os.environ["DISPLAY"] == ":986"


@pytest.mark.skipif(xvfb_path() is None, reason="Xvfb is not installed (scripts/setup.sh installs it)")
def test_opengl_is_probed_on_the_first_xvfb_of_a_process_only(monkeypatch):
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.setattr(renderer_module, "_XVFB_WITH_OPENGL", set())
    probed = []

    def counted(display, *args, **kwargs):
        probed.append(display)
        return probe_display(display, *args, **kwargs)

    monkeypatch.setattr(renderer_module, "probe_display", counted)
    camera = Camera("front", view_rotation("front"), np.zeros(3), 1.0)
    images, paths = [], []
    for _ in range(3):
        with OffscreenRenderer(red_box_container(), RenderSettings(width=64, height=48, backend="opengl")) as renderer:
            images.append(renderer.image(camera))
            paths.append(renderer.description)
    assert [d for d in probed if d] == [paths[0].split("Xvfb ")[1].split()[0]]  # the first Xvfb only
    assert all("Xvfb" in p and "OpenGL" in p for p in paths)
    red = [int(((i[..., 0] > 150) & (i[..., 1] < 100)).sum()) for i in images]
    assert red[0] > 0 and red == [red[0]] * 3 and all(np.array_equal(i, images[0]) for i in images)


@pytest.mark.parametrize("view", VIEW_NAMES)
def test_views_are_rotations_and_cameras_fit_the_points(view):
    rotation = view_rotation(view)
    assert np.allclose(rotation @ rotation.T, np.eye(3)) and np.linalg.det(rotation) == pytest.approx(1.0)
    points = np.array([[0.0, -0.3, 0.0], [0.2, 0.3, 1.8], [-0.1, 0.0, 0.9]])
    camera = fit_camera(view, points, 400, 300)
    pixels = camera.pixel(points, 400, 300)
    assert np.all(pixels >= 0.0) and np.all(pixels[:, 0] <= 400) and np.all(pixels[:, 1] <= 300)
    assert (pixels.max(axis=0) - pixels.min(axis=0)).max() > 0.7 * 300
    assert view_rotation("front")[0] @ [0, 1, 0] == pytest.approx(1.0)  # subject's left on the image right
    assert view_rotation("side")[0] @ [1, 0, 0] == pytest.approx(1.0)  # facing right


def test_render_settings_are_validated():
    with pytest.raises(HbexuInputError, match="width must be an integer in \\[16, 4096\\] pixels, got 5"):
        RenderSettings(width=5)
    with pytest.raises(HbexuInputError, match="backend must be one of"):
        RenderSettings(backend="vulkan")
    with pytest.raises(HbexuInputError, match="unknown view 'back'"):
        view_rotation("back")


def cli(argv):
    parser = argparse.ArgumentParser(prog="hbexu")
    add_render_command(parser.add_subparsers(dest="command", required=True))
    args = parser.parse_args(argv)
    return args.run(args)


def test_render_command_writes_images_and_names_the_path(tmp_path, capsys):
    code = cli(["render", "--out", str(tmp_path), "--view", "side", "--width", "200", "--height", "260",
                "--posture", "walking_mid_stance", "--backend", "raytracer"])
    out = capsys.readouterr().out
    assert code == 0
    assert (tmp_path / "walking_mid_stance_side.png").is_file()
    assert "walking_mid_stance_side.png" in out and "render path: Exudyn CPU raytracer" in out


def test_render_command_renders_a_motion(tmp_path, capsys, subject):
    standing = place_on_floor(subject.segments, subject.joints, {})
    samples = [{n: SegmentPose(p.position_m + [0.1 * k, 0.0, 0.0], p.rotation) for n, p in standing.items()}
               for k in range(4)]
    save_motion(tmp_path / "result" / "poses.npz", motion_from_poses([0.0, 0.1, 0.2, 0.3], samples))
    code = cli(["render", "--out", str(tmp_path / "frames"), "--motion", str(tmp_path / "result"), "--width", "160",
                "--height", "120", "--backend", "raytracer"])
    out = capsys.readouterr().out
    assert code == 0 and "motion.gif" in out and "render path:" in out
    assert len(list((tmp_path / "frames").glob("frame_*.png"))) == 4

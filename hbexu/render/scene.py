"""Images of the body model in a posture, and frame sequences and animations of a stored motion.

Both build an Exudyn system with :func:`hbexu.build_model` (no gravity, no limit connectors), attach the
segment meshes (and on request the contact spheres) with
:func:`hbexu.geometry.graphics.attach_segment_graphics`, add a floor, and render it with
:class:`hbexu.render.renderer.OffscreenRenderer`. A motion is shown by writing each frame's segment poses
into the node coordinates of that system (Exudyn's current and visualization configurations). A motion
with a vehicle track also shows its vehicle (:mod:`hbexu.geometry.vehicle_graphics`), moved to its position
in every frame; its camera then frames the body and the vehicle front over the whole motion.
"""

from __future__ import annotations

import io
import json
import shutil
import subprocess
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Mapping, Sequence

import numpy as np
from numpy.typing import NDArray

from hbexu.bodies.pose import SegmentPose
from hbexu.errors import HbexuInputError
from hbexu.files import atomic_write_bytes, output_dir
from hbexu.geometry.graphics import Palette, add_floor_graphics, attach_segment_graphics
from hbexu.geometry.meshes import segment_meshes
from hbexu.geometry.vehicle_graphics import (VehiclePalette, add_road_graphics, add_vehicle_graphics,
                                             place_vehicle_graphics, vehicle_framing_points)
from hbexu.posture import Posture, standing
from hbexu.render.camera import VIEW_NAMES, Camera, fit_camera
from hbexu.render.motion import Motion
from hbexu.render.overlay import annotate, time_label
from hbexu.render.renderer import OffscreenRenderer, RenderSettings, save_png
from hbexu.subject import Subject, make_subject
from hbexu.vehicles.catalog import SEED_VEHICLE, load_vehicle
from hbexu.vehicles.profile import VehicleGeometry

INFO_FILE = "render_info.json"
FLOOR_MARGIN_M = 0.8
FLOOR_TILE_M = 0.5
#: at most this many floor tiles along a side (larger floors get larger tiles; the scene stays small)
MAX_FLOOR_TILES = 200
#: floor margin around the body and the vehicle of a vehicle motion (the iso view sees far around it), m
VEHICLE_FLOOR_MARGIN_M = 2.5
#: a view of a posture shows at least this share of the body height above and below its centre, so that a
#: view along the body (top) shows it whole with the floor, scale bar and axes around it
MIN_VIEW_SHARE = 0.38


@dataclass(frozen=True)
class RenderResult:
    """What a rendering call wrote.

    Attributes
    ----------
    paths : tuple of Path
        Files written: PNG images (and, for a motion, the animation files), in order.
    backend : str
        ``"opengl"`` or ``"raytracer"``.
    description : str
        Which rendering path was used and why.
    seconds_per_image : float
        Mean wall time of one ``RedrawAndGetImage`` call, s.
    animations : tuple of Path
        The animation files among ``paths`` (GIF, MP4).
    """

    paths: tuple[Path, ...]
    backend: str
    description: str
    seconds_per_image: float
    animations: tuple[Path, ...] = field(default=())


@dataclass(frozen=True)
class RenderScene:
    """An Exudyn system showing one subject, ready to render.

    Attributes
    ----------
    system_container, mbs : Exudyn objects
        The container (keep it alive) and its assembled system.
    model : HumanModel
        The body model in the system.
    sample_points_local : Mapping[str, (K, 3) float]
        A subset of each segment mesh's vertices (segment frame, m), to fit cameras to the body.
    vehicle_item : Exudyn object index or None
        The ground object carrying the vehicle graphics, when the scene shows a vehicle.
    """

    system_container: Any = field(repr=False)
    mbs: Any = field(repr=False)
    model: Any = field(repr=False)
    sample_points_local: Mapping[str, NDArray[np.float64]] = field(repr=False)
    vehicle_item: Any = field(default=None, repr=False)

    def set_vehicle_position(self, position_m: NDArray[np.float64]) -> None:
        """Move the vehicle frame origin to a global position (m, shape (3,)); the scene must show a vehicle."""
        if self.vehicle_item is None:
            raise HbexuInputError("this render scene has no vehicle (build it with a vehicle)")
        place_vehicle_graphics(self.mbs, self.vehicle_item, position_m)

    def body_points_m(self, poses: Mapping[str, SegmentPose]) -> NDArray[np.float64]:
        """Global positions of the sample points for segment poses, shape (M, 3), m."""
        return np.vstack([poses[n].position_m + points @ poses[n].rotation.T
                          for n, points in self.sample_points_local.items()])

    def set_poses(self, poses: Mapping[str, SegmentPose]) -> None:
        """Move every body to a global pose (sets the node coordinates, current and visualization)."""
        import exudyn as exu
        from exudyn.rigidBodyUtilities import RotationMatrix2EulerParameters

        mbs = self.mbs
        coordinates = np.array(mbs.systemData.GetODE2Coordinates(configuration=exu.ConfigurationType.Current))
        for name, node in self.model.nodes.items():
            reference = np.array(mbs.GetNodeParameter(node, "referenceCoordinates"), dtype=float)
            if reference.size != 7:
                raise RuntimeError(f"render scene needs Euler-parameter nodes (7 coordinates), segment {name!r} "
                                   f"has {reference.size}")
            pose = poses[name]
            value = np.concatenate([pose.position_m, RotationMatrix2EulerParameters(pose.rotation)])
            # Euler parameters q and -q are the same rotation: keep the one nearer the reference
            if value[3:] @ reference[3:] < 0.0:
                value[3:] *= -1.0
            start = mbs.GetNodeODE2Index(node)
            coordinates[start:start + 7] = value - reference
        for configuration in (exu.ConfigurationType.Current, exu.ConfigurationType.Visualization):
            mbs.systemData.SetODE2Coordinates(coordinates.tolist(), configuration=configuration)


def build_render_scene(subject: Subject, posture: Posture | None = None, *, contact: bool = False,
                       palette: Palette | None = None, floor_centre_m: tuple[float, float] = (0.0, 0.0),
                       floor_size_m: float = 3.0, vehicle: VehicleGeometry | None = None,
                       vehicle_palette: VehiclePalette | None = None) -> RenderScene:
    """An assembled Exudyn system with the subject's body graphics and a floor, for rendering only.

    ``floor_centre_m`` (global x, y, m) and ``floor_size_m`` (m) place the checkerboard floor; ``vehicle``
    (:func:`hbexu.vehicles.catalog.load_vehicle`) adds that vehicle, placed with
    :meth:`RenderScene.set_vehicle_position`, and a road slab under the floor.
    """
    import exudyn as exu

    from hbexu.assembly.model import build_model

    container = exu.SystemContainer()
    mbs = container.AddSystem()
    model = build_model(mbs, subject, posture or standing(), gravity=False, limit_mode="off")
    attach_segment_graphics(mbs, model, contact=contact, palette=palette)
    tiles = min(MAX_FLOOR_TILES, max(2, int(round(floor_size_m / FLOOR_TILE_M))))
    add_floor_graphics(mbs, centre_m=floor_centre_m, size_m=floor_size_m, tiles=tiles, palette=palette)
    vehicle_item = None
    if vehicle is not None:
        add_road_graphics(mbs, centre_m=floor_centre_m, size_m=floor_size_m, palette=vehicle_palette)
        vehicle_item = add_vehicle_graphics(mbs, vehicle, palette=vehicle_palette)
    mbs.Assemble()
    samples = {name: np.asarray(mesh.vertices)[::7] for name, mesh in segment_meshes(subject).items()}
    return RenderScene(container, mbs, model, samples, vehicle_item)


def view_names(view: str) -> tuple[str, ...]:
    """The views meant by ``view``: one of :data:`VIEW_NAMES`, or ``"all"``."""
    if view == "all":
        return VIEW_NAMES
    if view not in VIEW_NAMES:
        raise HbexuInputError(f"unknown view {view!r}; allowed: {list(VIEW_NAMES) + ['all']}")
    return (view,)


def write_info(out_dir: Path, info: Mapping[str, Any], name: str = INFO_FILE) -> Path:
    """Write the JSON record of a rendering job (files, path used, timing) beside the images."""
    path = out_dir / name
    atomic_write_bytes(path, (json.dumps(info, indent=2) + "\n").encode("utf-8"))
    return path


def capture(renderer: OffscreenRenderer, camera: Camera, path: Path, label: str | None = None
            ) -> tuple[np.ndarray, float]:
    """Render one image with ``camera``, draw the scale bar, the axes and ``label`` (the time of a motion's
    image) on it (:func:`hbexu.render.overlay.annotate`), save it as ``path`` (PNG); returns it and its
    render time, s."""
    start = time.perf_counter()
    image = renderer.image(camera)
    seconds = time.perf_counter() - start
    image = annotate(image, camera, label)
    save_png(image, path)
    return image, seconds


def render_model_result(subject: Subject | None = None, posture: Posture | None = None,
                        out_dir: Path | str = ".", view: str = "front", width: int = 1024, height: int = 768,
                        contact: bool = False, *, backend: str = "auto", palette: Palette | None = None
                        ) -> RenderResult:
    """Render PNG images of the model in a posture; returns the files and the rendering path used.

    Parameters
    ----------
    subject : Subject, optional
        The body; :func:`hbexu.make_subject` defaults (1.79 m, 77 kg).
    posture : Posture, optional
        Joint angles; standing by default. The body stands on the floor (z = 0) facing +x.
    out_dir : path
        Folder for ``<posture>_<view>[_contact].png`` and ``render_info.json``; created if needed.
    view : str
        ``"front"``, ``"side"``, ``"iso"``, ``"top"`` or ``"all"``.
    width, height : int
        Image size, pixels.
    contact : bool
        Draw the contact spheres (meshes semi-transparent).
    backend : str
        ``"auto"``, ``"opengl"`` or ``"raytracer"`` (see :mod:`hbexu.render.renderer`).
    palette : Palette, optional
        Colours.
    """
    subject = subject or make_subject()
    posture = posture or standing()
    views = view_names(view)
    settings = RenderSettings(width=width, height=height, backend=backend)
    folder = output_dir(out_dir, "render folder")
    scene = build_render_scene(subject, posture, contact=contact, palette=palette)
    points = scene.body_points_m(scene.model.initial_poses)
    stature = float(np.ptp(points[:, 2]))
    paths, seconds = [], []
    with OffscreenRenderer(scene.system_container, settings) as renderer:
        for name in views:
            path = folder / f"{posture.name}_{name}{'_contact' if contact else ''}.png"
            camera = fit_camera(name, points, width, height, min_half_height_m=MIN_VIEW_SHARE * stature)
            seconds.append(capture(renderer, camera, path)[1])
            paths.append(path)
        backend_used, description = renderer.backend, renderer.description
    mean = float(np.mean(seconds))
    write_info(folder, {"images": [p.name for p in paths], "backend": backend_used, "description": description,
                         "seconds_per_image": mean, "subject": subject.name, "posture": posture.name,
                         "width": width, "height": height, "contact": contact})
    return RenderResult(tuple(paths), backend_used, description, mean)


def render_model(subject: Subject | None = None, posture: Posture | None = None, out_dir: Path | str = ".",
                 view: str = "front", width: int = 1024, height: int = 768, contact: bool = False, *,
                 backend: str = "auto", palette: Palette | None = None) -> list[Path]:
    """Render PNG images of the model in a posture; returns the image paths (see :func:`render_model_result`)."""
    return list(render_model_result(subject, posture, out_dir, view, width, height, contact, backend=backend,
                                    palette=palette).paths)


def frame_indices(time_s: NDArray[np.float64], max_frames: int) -> NDArray[np.int64]:
    """Indices of at most ``max_frames`` samples evenly spread in time, first and last included."""
    if max_frames < 1:
        raise HbexuInputError(f"max_frames must be >= 1, got {max_frames}")
    if time_s.size <= max_frames:
        return np.arange(time_s.size)
    targets = np.linspace(time_s[0], time_s[-1], max_frames)
    return np.unique(np.clip(np.searchsorted(time_s, targets), 0, time_s.size - 1))


def write_gif(images: Sequence[NDArray[np.uint8]], path: Path, frame_rate_hz: float) -> Path:
    """Write an animated GIF (looping) of RGB frames at ``frame_rate_hz`` playback frames per second."""
    from PIL import Image

    frames = [Image.fromarray(np.asarray(image, dtype=np.uint8)) for image in images]
    palette_frames = [frame.quantize(colors=255, method=Image.Quantize.MEDIANCUT) for frame in frames]
    buffer = io.BytesIO()
    palette_frames[0].save(buffer, format="GIF", save_all=True, append_images=palette_frames[1:], loop=0,
                           duration=max(20, int(round(1000.0 / frame_rate_hz))), optimize=False)
    atomic_write_bytes(path, buffer.getvalue())
    return path


def write_mp4(frame_pattern: Path, path: Path, frame_rate_hz: float) -> Path | None:
    """Encode numbered PNG frames (``frame_%04d.png`` pattern) as H.264 MP4 if ``ffmpeg`` is on PATH, else None."""
    ffmpeg = shutil.which("ffmpeg")
    if ffmpeg is None:
        return None
    command = [ffmpeg, "-y", "-loglevel", "error", "-framerate", f"{frame_rate_hz:g}", "-i", str(frame_pattern),
               "-vf", "pad=ceil(iw/2)*2:ceil(ih/2)*2", "-pix_fmt", "yuv420p", "-c:v", "libx264", str(path)]
    completed = subprocess.run(command, capture_output=True, text=True, check=False)
    if completed.returncode != 0:
        return None
    return path


def motion_subject(motion: Motion, subject: Subject | None = None) -> Subject:
    """The body of a motion: ``subject`` if given, else the motion's stature and mass if stored, else the default."""
    if subject is not None:
        return subject
    if motion.stature_m is not None and motion.mass_kg is not None:
        return make_subject(motion.stature_m, motion.mass_kg)
    return make_subject()


def motion_viewer_side_y(motion: Motion) -> float:
    """Side (sign of global y) of the side and iso cameras for a motion (see :func:`fit_camera`).

    With a vehicle, the side the pedestrian's front (pelvis x axis) faces at the first sample, so that the body
    is seen from the front beside the vehicle's path; without a vehicle, or when the body faces along the path, -1
    (the standard views).
    """
    if not motion.has_vehicle:
        return -1.0
    facing_y = float(motion.rotations["pelvis"][0][1, 0])
    return 1.0 if facing_y > 0.5 else -1.0


@dataclass(frozen=True)
class MotionStage:
    """A render scene for a motion, and the points of each sample that its cameras must show.

    Attributes
    ----------
    scene : RenderScene
        Body (and vehicle, when the motion has one) graphics and a floor under all of it.
    vehicle_points_local : (K, 3) float
        Vehicle points to frame (vehicle frame, m); empty without a vehicle.
    """

    scene: RenderScene
    vehicle_points_local: NDArray[np.float64] = field(repr=False)

    def framing_points_m(self, motion: Motion, index: int) -> NDArray[np.float64]:
        """Body sample points and vehicle points of sample ``index``, global, m, shape (M, 3)."""
        body = self.scene.body_points_m(motion.poses(index))[::3]
        if motion.vehicle_position_m is None:
            return body
        return np.vstack([body, self.vehicle_points_local + motion.vehicle_position_m[index]])

    def show(self, motion: Motion, index: int) -> None:
        """Put the body (and the vehicle) in the pose of sample ``index``."""
        self.scene.set_poses(motion.poses(index))
        if motion.vehicle_position_m is not None:
            self.scene.set_vehicle_position(motion.vehicle_position_m[index])


def motion_job(motion: Motion, subject: Subject | None, viewer_side_y: float | None, width: int, height: int,
               backend: str, out_dir: Path | str) -> tuple[Subject, float, RenderSettings, Path]:
    """What every rendering of a motion starts with: its subject, the camera side, the renderer settings
    and the output folder (created)."""
    side = motion_viewer_side_y(motion) if viewer_side_y is None else viewer_side_y
    folder = output_dir(out_dir, "render folder")
    return (motion_subject(motion, subject), side, RenderSettings(width=width, height=height, backend=backend),
            folder)


def motion_stage(motion: Motion, indices: NDArray[np.int64], *, subject: Subject, contact: bool = False,
                 palette: Palette | None = None, vehicle_palette: VehiclePalette | None = None) -> MotionStage:
    """Build the scene for the samples ``indices`` of ``motion``: a floor under the body's and the vehicle's
    path. The vehicle points are :func:`hbexu.geometry.vehicle_graphics.vehicle_framing_points` (none without
    a vehicle track); the vehicle is the motion's (the seed vehicle when the motion does not say).
    """
    floor_xy = [motion.positions_m[n][indices, :2] for n in motion.positions_m]
    vehicle_local = np.empty((0, 3))
    vehicle = None
    if motion.vehicle_position_m is not None:
        vehicle = load_vehicle(motion.vehicle or SEED_VEHICLE)
        vehicle_local = vehicle_framing_points(vehicle)
        floor_xy += [vehicle_local[:, :2] + motion.vehicle_position_m[i, :2] for i in indices]
    points_xy = np.vstack(floor_xy)
    low, high = points_xy.min(axis=0), points_xy.max(axis=0)
    centre_x, centre_y = (float(v) for v in 0.5 * (low + high))
    margin = VEHICLE_FLOOR_MARGIN_M if motion.has_vehicle else FLOOR_MARGIN_M
    floor_size = float(max(high - low) + 2.0 * margin)
    scene = build_render_scene(subject, contact=contact, palette=palette, floor_centre_m=(centre_x, centre_y),
                               floor_size_m=floor_size, vehicle=vehicle, vehicle_palette=vehicle_palette)
    return MotionStage(scene, vehicle_local)


def render_motion(motion: Motion, out_dir: Path | str, *, subject: Subject | None = None, view: str = "iso",
                  width: int = 800, height: int = 600, contact: bool = False, max_frames: int = 60,
                  frame_rate_hz: float = 15.0, backend: str = "auto", gif: bool = True, mp4: bool = True,
                  palette: Palette | None = None, vehicle_palette: VehiclePalette | None = None,
                  viewer_side_y: float | None = None) -> RenderResult:
    """Render a stored motion as numbered PNG frames plus an animated GIF (and an MP4 when ffmpeg exists).

    Parameters
    ----------
    motion : Motion
        Segment poses over time, optionally with a vehicle track (:func:`hbexu.render.motion.load_motion` reads
        ``poses.npz``); the vehicle is drawn at its position in every frame.
    out_dir : path
        Folder for ``frame_0000.png``..., ``motion.gif``, ``motion.mp4`` and ``render_info.json``.
    subject : Subject, optional
        The body; by default the motion's stature and mass if stored, else the default subject.
    view : str
        One of ``"front"``, ``"side"``, ``"iso"``, ``"top"``; the camera is fixed and shows the whole motion
        (with a vehicle: the body and the vehicle front).
    width, height : int
        Frame size, pixels.
    contact : bool
        Draw the contact spheres.
    max_frames : int
        At most this many frames, evenly spread over the motion's time span.
    frame_rate_hz : float
        Playback rate of the animation, frames per second (a slow motion of a short impact).
    backend : str
        ``"auto"``, ``"opengl"`` or ``"raytracer"``.
    gif, mp4 : bool
        Write the animated GIF / the MP4 (MP4 needs ``ffmpeg`` on PATH).
    palette : Palette, optional
        Colours of the body and floor.
    vehicle_palette : VehiclePalette, optional
        Colours of the vehicle.
    viewer_side_y : float, optional
        -1 or +1: global y side of the side and iso cameras; by default :func:`motion_viewer_side_y`.
    """
    if view not in VIEW_NAMES:
        raise HbexuInputError(f"motion view must be one of {list(VIEW_NAMES)}, got {view!r}")
    if not frame_rate_hz > 0.0:
        raise HbexuInputError(f"frame_rate_hz must be > 0, got {frame_rate_hz}")
    subject, side, settings, folder = motion_job(motion, subject, viewer_side_y, width, height, backend, out_dir)
    indices = frame_indices(motion.time_s, max_frames)
    stage = motion_stage(motion, indices, subject=subject, contact=contact, palette=palette, vehicle_palette=vehicle_palette)
    points = np.vstack([stage.framing_points_m(motion, int(i)) for i in indices])
    camera: Camera = fit_camera(view, points, width, height, viewer_side_y=side)
    paths, images, seconds = [], [], []
    with OffscreenRenderer(stage.scene.system_container, settings) as renderer:
        for number, index in enumerate(indices):
            stage.show(motion, int(index))
            renderer.redraw(stage.scene.mbs)
            path = folder / f"frame_{number:04d}.png"
            image, elapsed = capture(renderer, camera, path, time_label(float(motion.time_s[index])))
            seconds.append(elapsed)
            paths.append(path)
            images.append(image)
        backend_used, description = renderer.backend, renderer.description
    animations = []
    if gif:
        animations.append(write_gif(images, folder / "motion.gif", frame_rate_hz))
    if mp4:
        movie = write_mp4(folder / "frame_%04d.png", folder / "motion.mp4", frame_rate_hz)
        if movie is not None:
            animations.append(movie)
    mean = float(np.mean(seconds))
    write_info(folder, {"frames": [p.name for p in paths], "animations": [p.name for p in animations],
                         "frame_times_s": [float(motion.time_s[i]) for i in indices], "backend": backend_used,
                         "description": description, "seconds_per_image": mean, "subject": subject.name,
                         "view": view, "viewer_side_y": side, "vehicle": (motion.vehicle or SEED_VEHICLE) if motion.has_vehicle else None, "width": width,
                         "height": height, "contact": contact, "frame_rate_hz": frame_rate_hz})
    return RenderResult(tuple(paths + animations), backend_used, description, mean, tuple(animations))

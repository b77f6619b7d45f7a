"""Still images of a stored motion at chosen instants (first contact, head impact, end, ...), for reports.

Each instant is shown in the pose at that time, interpolated between the stored samples
(:meth:`hbexu.render.motion.Motion.at_times`; a time up to one sample interval outside the stored span is
shown at the span's end and labelled with that time), in one or more views; the time is stamped on each
image. By default all stills of a
view share one fixed camera that shows the body and the vehicle at every chosen instant (the vehicle's travel is
seen against the floor); with ``framing="follow"`` they share one image scale (the largest any instant
needs) but each is centred on the body and the vehicle of its instant, so that the body is larger. Files are
named ``key_t<time>s_<view>.png`` with the time shown in seconds to 0.1 ms (:func:`key_frame_name`), next
to ``key_frames.json``.
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path
from typing import Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray

from hbexu.errors import HbexuInputError
from hbexu.geometry.graphics import Palette
from hbexu.geometry.vehicle_graphics import VehiclePalette
from hbexu.render.camera import FRAMINGS, Camera, fit_camera
from hbexu.render.motion import Motion, load_motion
from hbexu.render.renderer import OffscreenRenderer
from hbexu.render.overlay import time_label
from hbexu.render.scene import RenderResult, capture, motion_job, motion_stage, view_names, write_info
from hbexu.subject import Subject
from hbexu.vehicles.catalog import SEED_VEHICLE

KEY_FRAMES_INFO = "key_frames.json"


def key_frame_name(time_s: float, view: str) -> str:
    """File name of the still at ``time_s`` (s) in ``view``, e.g. ``key_t0.0842s_side.png``."""
    return f"key_t{time_s:.4f}s_{view}.png"


def shown_times(time_s: NDArray[np.float64], times_s: ArrayLike) -> NDArray[np.float64]:
    """The times (s) the stills show: ``times_s``, a time up to one sample interval outside the motion moved to
    its first or last sample (so that 0.0 s finds a motion whose first sample is at the first solver step).

    Raises
    ------
    HbexuInputError
        When a time is not finite or lies further outside.
    """
    wanted = np.asarray(times_s, dtype=float).reshape(-1)
    if wanted.size == 0 or not np.all(np.isfinite(wanted)):
        raise HbexuInputError(f"key frame times must be one or more finite numbers (s), got {wanted.tolist()}")
    interval = float(np.median(np.diff(time_s))) if time_s.size > 1 else 0.0
    low, high = time_s[0] - interval, time_s[-1] + interval
    outside = [float(t) for t in wanted if not low <= t <= high]
    if outside:
        raise HbexuInputError(f"key frame time(s) {outside} s outside the motion, which runs from "
                              f"{time_s[0]:.6g} s to {time_s[-1]:.6g} s")
    return np.clip(wanted, time_s[0], time_s[-1])


def render_key_frames_result(source: Motion | Path | str, out_dir: Path | str,
                             times_s: Sequence[float] | None = None, *, view: str = "side", width: int = 1024,
                             height: int = 768, subject: Subject | None = None, contact: bool = False,
                             backend: str = "auto", palette: Palette | None = None,
                             vehicle_palette: VehiclePalette | None = None, viewer_side_y: float | None = None,
                             framing: str = "fixed") -> RenderResult:
    """Render PNG stills of a motion at chosen instants; returns the files and the rendering path used.

    Parameters
    ----------
    source : Motion or path
        The motion, or a ``poses.npz`` file or a result folder holding one (with or without a vehicle track).
    out_dir : path
        Folder for the images (:func:`key_frame_name`) and ``key_frames.json``; created if needed.
    times_s : sequence of float, optional
        Instants to show, s; each in the pose at that time (see the module docstring). Default: the first,
        middle and last sample.
    view : str
        ``"front"``, ``"side"``, ``"iso"``, ``"top"`` or ``"all"`` (every view for every instant).
    width, height : int
        Image size, pixels.
    subject : Subject, optional
        The body; by default the motion's stature and mass if stored, else the default subject.
    contact : bool
        Draw the contact spheres.
    backend : str
        ``"auto"``, ``"opengl"`` or ``"raytracer"`` (see :mod:`hbexu.render.renderer`).
    palette, vehicle_palette : optional
        Colours of the body and floor, and of the vehicle.
    viewer_side_y : float, optional
        -1 or +1: global y side of the side and iso cameras; by default
        :func:`hbexu.render.scene.motion_viewer_side_y`.
    framing : str
        ``"fixed"``: one camera per view for all instants; ``"follow"``: one scale per view, each still
        centred on its instant (see the module docstring).

    Returns
    -------
    RenderResult
        ``paths`` ordered by instant, then by view.
    """
    motion = source if isinstance(source, Motion) else load_motion(source)
    views = view_names(view)
    if framing not in FRAMINGS:
        raise HbexuInputError(f"key frame framing must be one of {list(FRAMINGS)}, got {framing!r}")
    if times_s is None:
        times_s = [float(motion.time_s[0]), float(motion.time_s[motion.frame_count // 2]), float(motion.time_s[-1])]
    shown = shown_times(motion.time_s, times_s)
    names = [key_frame_name(float(t), v) for t in shown for v in views]
    repeated = sorted({n for n in names if names.count(n) > 1})
    if repeated:
        raise HbexuInputError(f"key frame times {list(times_s)} s give the same image more than once: {repeated}")
    order = np.argsort(shown)
    motion = motion.at_times(shown[order])  # sample k of this motion is the instant order[k]
    indices = np.argsort(order)
    subject, side, settings, folder = motion_job(motion, subject, viewer_side_y, width, height, backend, out_dir)
    stage = motion_stage(motion, indices, subject=subject, contact=contact, palette=palette, vehicle_palette=vehicle_palette)
    cameras: dict[tuple[int, str], Camera] = {}
    points = {int(i): stage.framing_points_m(motion, int(i)) for i in indices}
    for name in views:
        if framing == "fixed":
            fixed = fit_camera(name, np.vstack(list(points.values())), width, height, viewer_side_y=side)
            cameras.update({(i, name): fixed for i in points})
            continue
        fitted = {i: fit_camera(name, p, width, height, viewer_side_y=side) for i, p in points.items()}
        half_height = max(camera.half_height_m for camera in fitted.values())
        cameras.update({(i, name): replace(camera, half_height_m=half_height) for i, camera in fitted.items()})
    paths, seconds = [], []
    with OffscreenRenderer(stage.scene.system_container, settings) as renderer:
        for index in indices:
            stage.show(motion, int(index))
            renderer.redraw(stage.scene.mbs)
            for name in views:
                path = folder / key_frame_name(float(motion.time_s[index]), name)
                seconds.append(capture(renderer, cameras[(int(index), name)], path,
                                       time_label(float(motion.time_s[index])))[1])
                paths.append(path)
        backend_used, description = renderer.backend, renderer.description
    mean = float(np.mean(seconds))
    info = {"images": [p.name for p in paths], "requested_times_s": [float(t) for t in times_s],
            "shown_times_s": [float(motion.time_s[i]) for i in indices], "views": list(views),
            "poses": "interpolated between the stored samples (positions linear, rotations slerp)",
            "viewer_side_y": side, "framing": framing, "vehicle": (motion.vehicle or SEED_VEHICLE) if motion.has_vehicle else None, "backend": backend_used,
            "description": description, "seconds_per_image": mean, "subject": subject.name, "width": width,
            "height": height, "contact": contact}
    write_info(folder, info, KEY_FRAMES_INFO)
    return RenderResult(tuple(paths), backend_used, description, mean)


def render_key_frames(source: Motion | Path | str, out_dir: Path | str, times_s: Sequence[float] | None = None, *,
                      view: str = "side", width: int = 1024, height: int = 768, subject: Subject | None = None,
                      contact: bool = False, backend: str = "auto", palette: Palette | None = None,
                      vehicle_palette: VehiclePalette | None = None, viewer_side_y: float | None = None,
                      framing: str = "fixed") -> list[Path]:
    """Render PNG stills of a motion at chosen instants; returns the image paths, ordered by instant then view.

    See :func:`render_key_frames_result` for the parameters.
    """
    return list(render_key_frames_result(source, out_dir, times_s, view=view, width=width, height=height,
                                         subject=subject, contact=contact, backend=backend, palette=palette,
                                         vehicle_palette=vehicle_palette, viewer_side_y=viewer_side_y,
                                         framing=framing).paths)

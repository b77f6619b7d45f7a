"""The ``hbexu render`` subcommand: images of a posture, frames and an animation of a stored motion, or stills
of a stored motion at chosen instants (``--at``)."""

from __future__ import annotations

import argparse
from typing import Any

from hbexu.arguments import add_allow_failed_option, finite_float, positive_int
from hbexu.render.camera import FRAMINGS, VIEW_NAMES
from hbexu.render.renderer import BACKENDS

DEFAULT_WIDTH, DEFAULT_HEIGHT = 1024, 768
#: view used when --view is not given: a posture, a motion's animation, a motion's stills
DEFAULT_VIEWS = {"posture": "front", "motion": "iso", "key_frames": "side"}


def _render(args: argparse.Namespace) -> int:
    from hbexu.errors import HbexuInputError
    from hbexu.files import output_dir
    from hbexu.posture import named_posture
    from hbexu.render.key_frames import render_key_frames_result
    from hbexu.render.motion import load_motion
    from hbexu.render.scene import render_model_result, render_motion
    from hbexu.subject import make_subject

    if args.motion is None and args.at is not None:
        raise HbexuInputError("render --at needs --motion (the stored motion to take the instants from)")
    motion = None if args.motion is None else load_motion(args.motion, allow_failed=args.allow_failed)
    output_dir(args.out, "--out")
    if motion is None:
        subject = _subject(args, make_subject)
        result = render_model_result(subject, named_posture(args.posture, subject.joints), args.out,
                                     args.view or DEFAULT_VIEWS["posture"], args.width, args.height, args.contact,
                                     backend=args.backend)
        written = list(result.paths)
    else:
        subject = None
        if args.stature is not None or args.mass is not None or motion.stature_m is None or motion.mass_kg is None:
            subject = _subject(args, make_subject)
        if args.at is not None:
            result = render_key_frames_result(motion, args.out, args.at,
                                              view=args.view or DEFAULT_VIEWS["key_frames"], width=args.width,
                                              height=args.height, subject=subject, contact=args.contact,
                                              backend=args.backend, framing=args.framing)
            written = list(result.paths)
        else:
            view = args.view or DEFAULT_VIEWS["motion"]
            view = DEFAULT_VIEWS["motion"] if view == "all" else view
            result = render_motion(motion, args.out, subject=subject, view=view, width=args.width,
                                   height=args.height, contact=args.contact, max_frames=args.frames,
                                   frame_rate_hz=args.fps, backend=args.backend)
            frames = [p for p in result.paths if p not in result.animations]
            print(f"wrote {len(frames)} frames {frames[0]} ... {frames[-1]}")
            written = list(result.animations)
    for path in written:
        print(f"wrote {path}")
    print(f"render path: {result.description}; {result.seconds_per_image:.3f} s per image")
    return 0


def _subject(args: argparse.Namespace, make_subject: Any) -> Any:
    from hbexu.subject import ROBBINS_AVERAGE_MALE_MASS_KG, ROBBINS_AVERAGE_MALE_STATURE_M

    stature = ROBBINS_AVERAGE_MALE_STATURE_M if args.stature is None else args.stature
    mass = ROBBINS_AVERAGE_MALE_MASS_KG if args.mass is None else args.mass
    return make_subject(stature, mass)


def add_render_command(subparsers: Any) -> argparse.ArgumentParser:
    """Add ``render`` to the subcommands of the ``hbexu`` parser (``subparsers`` from ``add_subparsers``).

    The command sets ``run`` to its handler (as the other subcommands do); the handler returns 0.
    """
    from hbexu.posture import POSTURE_NAMES

    render = subparsers.add_parser(
        "render", help="PNG images of the model (Exudyn renderer, no screen needed)",
        description="Render the body model with Exudyn's renderer: OpenGL on the X display, on a private Xvfb "
                    "when there is no display, otherwise the CPU raytracer. Writes into --out: "
                    "<posture>_<view>.png and render_info.json; with --motion, a stored motion (poses.npz; with "
                    "its van when it has a van track) as frame_0000.png ..., motion.gif (and motion.mp4 when "
                    "ffmpeg is installed) and render_info.json; with --motion and --at, stills at those instants "
                    "instead, key_t<time>s_<view>.png and key_frames.json. Every image shows the floor, a scale "
                    "bar and the global axes; motion images their time.")
    render.add_argument("--out", required=True, help="output folder (created if needed)")
    render.add_argument("--view", choices=list(VIEW_NAMES) + ["all"], default=None,
                        help="camera view: front for a posture, iso for a motion's animation (also for 'all'), "
                             "side for --at stills ('all': every view)")
    render.add_argument("--width", type=positive_int, default=DEFAULT_WIDTH, help=f"image width, pixels ({DEFAULT_WIDTH})")
    render.add_argument("--height", type=positive_int, default=DEFAULT_HEIGHT, help=f"image height, pixels ({DEFAULT_HEIGHT})")
    render.add_argument("--contact", action="store_true", help="draw the contact spheres (meshes transparent)")
    render.add_argument("--posture", choices=list(POSTURE_NAMES), default="standing", help="posture (standing)")
    render.add_argument("--stature", type=finite_float, default=None, help="stature, m (1.79, or the motion's)")
    render.add_argument("--mass", type=finite_float, default=None, help="body mass, kg (77, or the motion's)")
    render.add_argument("--motion", default=None, metavar="RESULT_DIR_OR_POSES_NPZ",
                        help="render a stored motion: a poses.npz file or a result folder holding one")
    render.add_argument("--frames", type=positive_int, default=60, help="motion: at most this many frames (60)")
    render.add_argument("--fps", type=finite_float, default=15.0, help="motion: animation playback frame rate (15)")
    render.add_argument("--at", type=finite_float, nargs="+", default=None, metavar="TIME_S",
                        help="motion: instead of the animation, stills at these times, s from time zero (first "
                             "vehicle contact; the simulation starts before it, at a negative time), the pose at "
                             "each time interpolated between the stored samples, e.g. --at -0.0178 0 0.0667 0.2822")
    render.add_argument("--framing", choices=list(FRAMINGS), default="fixed",
                        help="--at stills: one fixed camera for all instants, or one scale with each still "
                             "centred on its instant (fixed)")
    render.add_argument("--backend", choices=list(BACKENDS), default="auto",
                        help="auto: OpenGL on a display or Xvfb, else the raytracer (auto)")
    add_allow_failed_option(render)
    render.set_defaults(run=_render)
    return render

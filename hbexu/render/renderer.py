"""Off-screen images from Exudyn's renderer: OpenGL on an X display (a private Xvfb if needed) or the CPU raytracer.

Path selection (``backend="auto"``):

1. ``DISPLAY`` is set and OpenGL works there: Exudyn's OpenGL renderer on that display;
2. otherwise, ``Xvfb`` is on PATH: hbexu starts a private Xvfb and, if OpenGL works there (probed on the first Xvfb
   of a process), renders on it;
3. otherwise: Exudyn's CPU raytracer (``RedrawAndGetImage(useRaytracer=True)``), which needs no X server.

"OpenGL works" means :func:`hbexu.render.display.probe_display` saw a child process start the renderer, draw
and read an image back within ``RenderSettings.display_timeout_s``: ``SC.renderer.Start()`` in this process
would abort it (SIGABRT) on a display that refuses the client, and hang on one that never answers. If
``Start()`` still reports failure, the raytracer is used.
"""

from __future__ import annotations

import os
import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from hbexu.errors import HbexuInputError
from hbexu.render.camera import Camera
from hbexu.render.display import PROBE_TIMEOUT_S, DisplayError, VirtualDisplay, probe_display, xvfb_path

BACKENDS: tuple[str, ...] = ("auto", "opengl", "raytracer")
MAX_IMAGE_SIZE = 4096
RAYTRACER_SHADOW = 0.25
RGBA = tuple[float, float, float, float]
#: the Xvfb executables on which OpenGL has worked in this process: a later Xvfb of the same one is not probed
#: again (the probe's child process takes 0.6 s of the 1 s a renderer takes to start; a report starts four)
_XVFB_WITH_OPENGL: set[str] = set()


@dataclass(frozen=True)
class RenderSettings:
    """Image size, rendering path and look.

    Attributes
    ----------
    width, height : int
        Image size, pixels (16 ... 4096).
    backend : str
        ``"auto"`` (see the module docstring), ``"opengl"`` (fail when no display can be had) or ``"raytracer"``.
    background : RGBA
        Background colour at the top of the image.
    background_bottom : RGBA
        Background colour at the bottom (a vertical gradient).
    shadows : bool
        Shadows of the key light (raytracer only: with them OpenGL image capture fails under Xvfb).
    display_timeout_s : float
        How long the test render on a display (:func:`hbexu.render.display.probe_display`) may take, s.
    """

    width: int = 1024
    height: int = 768
    backend: str = "auto"
    background: RGBA = (1.0, 1.0, 1.0, 1.0)
    background_bottom: RGBA = (0.90, 0.92, 0.95, 1.0)
    shadows: bool = True
    display_timeout_s: float = PROBE_TIMEOUT_S

    def __post_init__(self) -> None:
        for name in ("width", "height"):
            value = getattr(self, name)
            if not isinstance(value, (int, np.integer)) or not 16 <= value <= MAX_IMAGE_SIZE:
                raise HbexuInputError(f"image {name} must be an integer in [16, {MAX_IMAGE_SIZE}] pixels, "
                                      f"got {value!r}")
        if self.backend not in BACKENDS:
            raise HbexuInputError(f"render backend must be one of {list(BACKENDS)}, got {self.backend!r}")
        if not (isinstance(self.display_timeout_s, (int, float)) and 0.0 < self.display_timeout_s <= 600.0):
            raise HbexuInputError(f"display_timeout_s must be in (0, 600] s, got {self.display_timeout_s!r}")


def configure_visualization(system_container: Any, settings: RenderSettings) -> None:
    """Visualization settings for clean images: no text, no joints or markers, soft light, gradient background."""
    v = system_container.visualizationSettings
    v.general.graphicsUpdateInterval = 0.005
    v.general.showSolverInformation = False
    v.general.showSolutionInformation = False
    v.general.showSolverTime = False
    v.general.showHelpOnStartup = 0
    v.general.backgroundColor = list(settings.background)
    v.general.backgroundColorBottom = list(settings.background_bottom)
    v.general.useGradientBackground = True
    v.view0.window.showComputationInfo = False
    v.view0.window.renderWindowSize = [int(settings.width), int(settings.height)]
    # drawCoordinateSystem = 0 makes Exudyn's OpenGL renderer drop most triangles (seen with 1.13.6 on Mesa
    # under Xvfb); draw it, but too small to see, with invisible text
    v.view0.scene.drawCoordinateSystem = 2
    v.general.coordinateSystemSize = 1e-6
    v.general.textColor = [1.0, 1.0, 1.0, 0.0]
    v.view0.scene.drawWorldBasis = False
    v.view0.scene.showMeshEdges = False
    v.view0.camera.perspective = 0
    for group in (v.nodes, v.connectors, v.markers, v.loads, v.sensors):
        group.show = False
    v.raytracer.advanced.showText = False
    v.exportImages.saveImageFormat = "PNG"
    gl = v.openGL
    gl.lightModelAmbient = [0.42, 0.42, 0.45, 1.0]
    gl.materialShininess = 12.0
    gl.materialSpecular = [0.12, 0.12, 0.12, 1.0]
    gl.advanced.lightModelTwoSide = False
    gl.advanced.shadeModelSmooth = True
    # key light from the viewer's upper left, fill light from the right, both fixed to the camera
    gl.light0.useCameraFrame = True
    gl.light0.position = [-0.45, 0.6, 1.0, 0.0]
    gl.light0.diffuse = 0.62
    gl.light0.specular = 0.15
    gl.light0.shadow = 0.0  # shadows break OpenGL image capture under Xvfb; the raytracer sets them
    gl.light1.useCameraFrame = True
    gl.light1.position = [0.8, 0.1, 0.6, 0.0]
    gl.light1.diffuse = 0.22
    gl.light1.specular = 0.0
    gl.light1.shadow = 0.0


@dataclass
class OffscreenRenderer:
    """Renders images of one Exudyn ``SystemContainer`` by the path chosen on entry (a ``with`` block).

    Attributes
    ----------
    system_container : exudyn.SystemContainer
        Container of an assembled system with body graphics.
    settings : RenderSettings
        Size, path and look.
    backend : str
        ``"opengl"`` or ``"raytracer"`` once entered.
    description : str
        Human-readable account of the path used (which display, or that no X server was needed).
    """

    system_container: Any
    settings: RenderSettings = field(default_factory=RenderSettings)
    backend: str = field(default="", init=False)
    description: str = field(default="", init=False)
    _display: VirtualDisplay | None = field(default=None, init=False, repr=False)
    _started: bool = field(default=False, init=False, repr=False)

    def __enter__(self) -> "OffscreenRenderer":
        configure_visualization(self.system_container, self.settings)
        requested = self.settings.backend
        notes: list[str] = []
        where = None
        if requested in ("auto", "opengl"):
            timeout = self.settings.display_timeout_s
            display = os.environ.get("DISPLAY")
            probe = probe_display(display, timeout)
            if probe.works:
                where = f"X display {display}"
            elif display:
                notes.append(f"DISPLAY={display}: {probe.reason}")
            executable = xvfb_path()
            if where is None and executable is not None:
                try:
                    self._display = VirtualDisplay(width=max(1280, self.settings.width + 64),
                                                   height=max(1024, self.settings.height + 64)).__enter__()
                    probe = None if executable in _XVFB_WITH_OPENGL else probe_display(self._display.display, timeout)
                    if probe is None or probe.works:
                        _XVFB_WITH_OPENGL.add(executable)
                        where = f"Xvfb {self._display.display} started by hbexu"
                    else:
                        notes.append(f"Xvfb started by hbexu: {probe.reason}")
                        self._stop_display()
                except DisplayError as error:
                    notes.append(str(error))
            elif where is None:
                notes.append("Xvfb is not installed" if display else "no DISPLAY and Xvfb is not installed")
            if where is not None:
                self._started = bool(self.system_container.renderer.Start())
                if self._started:
                    self.system_container.renderer.DoIdleTasks(waitSeconds=0.05)
                else:
                    notes.append(f"renderer.Start() failed on {where}")
                    if self._display is not None:  # probe the next Xvfb again
                        _XVFB_WITH_OPENGL.discard(executable)
                    self._stop_display()
            if not self._started and requested == "opengl":
                raise DisplayError("OpenGL rendering requested but not possible: " + "; ".join(notes))
        if self._started:
            self.backend = "opengl"
            self.description = f"Exudyn OpenGL renderer on {where}" + (f" ({'; '.join(notes)})" if notes else "")
        else:
            self.backend = "raytracer"
            light = self.system_container.visualizationSettings.openGL.light0
            light.shadow = RAYTRACER_SHADOW if self.settings.shadows else 0.0
            reason = f" ({'; '.join(notes)})" if notes else ""
            self.description = f"Exudyn CPU raytracer, no X server needed{reason}"
        return self

    def image(self, camera: Camera) -> NDArray[np.uint8]:
        """RGB image of the current system state seen by ``camera``, shape (height, width, 3), uint8."""
        if not self.backend:
            raise RuntimeError("OffscreenRenderer.image() called outside its with block")
        sc = self.system_container
        gl = sc.visualizationSettings.openGL.advanced
        # the raytracer's first image takes the view from these settings (transposed rotation)
        gl.initialModelRotation = camera.rotation.T.tolist()
        gl.initialCenterPoint = camera.screen_centre()
        gl.initialZoom = float(camera.half_height_m)
        sc.renderer.SetModelView(zoom=float(camera.half_height_m), rotationVector=camera.rotation_vector(),
                                 centerPoint=camera.screen_centre())
        if self.backend == "opengl":
            sc.renderer.DoIdleTasks(waitSeconds=0.01)
            image = sc.renderer.RedrawAndGetImage(useRaytracer=False)
        else:
            image = sc.renderer.RedrawAndGetImage(useRaytracer=True)
        image = np.ascontiguousarray(np.asarray(image, dtype=np.uint8)[:, :, :3])
        if image.shape[:2] != (self.settings.height, self.settings.width):
            raise RuntimeError(f"Exudyn returned an image of {image.shape[1]} x {image.shape[0]} pixels, "
                               f"expected {self.settings.width} x {self.settings.height}")
        return image

    def redraw(self, mbs: Any) -> None:
        """Tell the renderer that the system state changed (before the next :meth:`image`)."""
        mbs.SendRedrawSignal()
        if self.backend == "opengl":
            self.system_container.renderer.DoIdleTasks(waitSeconds=0.005)

    def _stop_display(self) -> None:
        if self._display is not None:
            self._display.__exit__(None, None, None)
            self._display = None

    def __exit__(self, *exc: object) -> None:
        if self._started:
            self.system_container.renderer.Stop()
            self._started = False
        self._stop_display()


def save_png(image: NDArray[np.uint8], path: os.PathLike | str) -> None:
    """Write an RGB image (H, W, 3) uint8 as PNG."""
    import io

    from PIL import Image

    from hbexu.files import atomic_write_bytes

    buffer = io.BytesIO()
    Image.fromarray(np.asarray(image, dtype=np.uint8)).save(buffer, format="PNG", optimize=False)
    atomic_write_bytes(path, buffer.getvalue())


def timed(function: Any, *args: Any) -> tuple[Any, float]:
    """``function(*args)`` and its wall time, s."""
    start = time.perf_counter()
    result = function(*args)
    return result, time.perf_counter() - start

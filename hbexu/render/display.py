"""X displays for Exudyn's OpenGL renderer: does one really work, and a virtual one (Xvfb) when there is none.

Exudyn's ``SC.renderer.Start()`` ends the whole process (SIGABRT) when the X server refuses it (no
display, a server that wants a cookie the client lacks, a socket that accepts and closes), and hangs when
the server never answers. A socket that connects is therefore not a working display. hbexu uses a display
only after :func:`probe_display` has seen a real round trip succeed there in a child process, with a
timeout: open the display, start Exudyn's OpenGL renderer, draw a red box and read the image back. Before
that, :func:`display_answers` sends the X11 connection setup and waits (briefly) for a well-formed reply,
so that sockets that close, answer garbage or stay silent are rejected at once.
"""

from __future__ import annotations

import os
import shutil
import socket
import struct
import subprocess
import sys
import time
from dataclasses import dataclass, field
from typing import Any, Mapping

from hbexu.errors import HbexuInputError

X_SOCKET_DIR = "/tmp/.X11-unix"
X_TCP_BASE_PORT = 6000
#: how long the X11 connection setup may take to be answered, s
HANDSHAKE_TIMEOUT_S = 2.0
#: how long the child process's round trip (import Exudyn, start OpenGL, draw, read back) may take, s
PROBE_TIMEOUT_S = 20.0
#: the X11 connection setup request: little-endian, protocol 11.0, no authorisation
_SETUP_REQUEST = struct.pack("<BxHHHHxx", ord("l"), 11, 0, 0, 0)
#: what the first byte of the server's reply may be: failed, success, authenticate
_REPLY_KINDS = {0: "failed", 1: "success", 2: "authenticate"}
#: the child's last output line after a successful round trip
_PROBE_OK = "hbexu-display-probe: ok"


class DisplayError(RuntimeError):
    """A virtual X server could not be started, or OpenGL was requested where no display works."""


def _display_number(display: str) -> tuple[str, int] | None:
    """Host and display number of a DISPLAY string such as ``:0``, ``:1.0`` or ``host:10.0``."""
    host, sep, rest = display.rpartition(":")
    if not sep:
        return None
    number = rest.split(".")[0]
    if not number.isdigit():
        return None
    return host, int(number)


def _connect(display: str, timeout_s: float) -> socket.socket | None:
    """A connected socket to the X server of ``display``, or None."""
    parsed = _display_number(display)
    if parsed is None:
        return None
    host, number = parsed
    if host in ("", "unix"):
        path = f"{X_SOCKET_DIR}/X{number}"
        for address in (path, "\0" + path):
            probe = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
            probe.settimeout(timeout_s)
            try:
                probe.connect(address)
                return probe
            except OSError:
                probe.close()
        return None
    try:
        return socket.create_connection((host, X_TCP_BASE_PORT + number), timeout=timeout_s)
    except OSError:
        return None


def x_handshake(display: str | None, timeout_s: float = HANDSHAKE_TIMEOUT_S) -> str | None:
    """The kind of reply (``"success"``, ``"failed"``, ``"authenticate"``) of the X server on ``display`` to
    a connection setup without authorisation; None when nothing that speaks X11 answers within ``timeout_s``.

    Local displays (``:N``, ``unix:N``) are reached on their socket in ``/tmp/.X11-unix`` (or the abstract
    socket of the same name), others on TCP port 6000 + N. No X library is loaded. A server that wants a
    cookie answers ``"failed"`` here and may still accept a client that has the cookie.
    """
    if not display:
        return None
    connection = _connect(display, timeout_s)
    if connection is None:
        return None
    deadline = time.monotonic() + timeout_s
    with connection:
        try:
            connection.sendall(_SETUP_REQUEST)
            reply = b""
            while len(reply) < 8:
                connection.settimeout(max(deadline - time.monotonic(), 1e-3))
                chunk = connection.recv(8 - len(reply))
                if not chunk:
                    return None
                reply += chunk
        except OSError:  # timeout, reset
            return None
    kind = _REPLY_KINDS.get(reply[0])
    major = struct.unpack("<H", reply[2:4])[0]
    if kind is None or (kind != "authenticate" and major != 11):
        return None
    return kind


def display_answers(display: str | None, timeout_s: float = HANDSHAKE_TIMEOUT_S) -> bool:
    """True when an X server on ``display`` answers the X11 connection setup with a well-formed reply."""
    return x_handshake(display, timeout_s) is not None


@dataclass(frozen=True)
class DisplayProbe:
    """Whether OpenGL rendering works on an X display, as seen by :func:`probe_display`.

    Attributes
    ----------
    display : str or None
        The DISPLAY string probed.
    works : bool
        True when the child process started Exudyn's OpenGL renderer, drew and read the image back.
    reason : str
        Why not (empty when it works).
    seconds : float
        Wall time of the probe, s.
    """

    display: str | None
    works: bool
    reason: str
    seconds: float


def probe_display(display: str | None, timeout_s: float = PROBE_TIMEOUT_S,
                  environ: Mapping[str, str] | None = None) -> DisplayProbe:
    """Try OpenGL rendering on ``display`` in a child process (with ``environ``, default this process's
    environment, and ``DISPLAY`` set), killed after ``timeout_s``; never aborts or hangs the caller."""
    started = time.perf_counter()

    def result(works: bool, reason: str = "") -> DisplayProbe:
        return DisplayProbe(display, works, reason, time.perf_counter() - started)

    if not display:
        return result(False, "no DISPLAY")
    kind = x_handshake(display, min(HANDSHAKE_TIMEOUT_S, timeout_s))
    if kind is None:
        return result(False, f"no X server answers on {display}")
    environment = dict(os.environ if environ is None else environ)
    environment["DISPLAY"] = display
    environment.pop("EXUDYN_SUPPRESS_UI_WINDOW_OPEN", None)
    # the child imports this package from where the caller found it
    package_root = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    environment["PYTHONPATH"] = os.pathsep.join(p for p in (package_root, environment.get("PYTHONPATH")) if p)
    command = [sys.executable, "-c", "from hbexu.render.display import probe_child; probe_child()"]
    try:
        completed = subprocess.run(command, env=environment, stdin=subprocess.DEVNULL, capture_output=True,
                                   text=True, timeout=timeout_s, check=False)
    except subprocess.TimeoutExpired:
        return result(False, f"OpenGL on {display} did not answer within {timeout_s:g} s")
    lines = completed.stdout.strip().splitlines()
    if completed.returncode == 0 and lines and lines[-1] == _PROBE_OK:
        return result(True)
    if completed.returncode < 0:
        how = f"ended by signal {-completed.returncode}"
    else:
        last = (completed.stderr.strip().splitlines() or lines or [""])[-1][:160]
        how = f"exit code {completed.returncode}{': ' + last if last else ''}"
    return result(False, f"OpenGL test render on {display} failed ({how}; X server answered '{kind}')")


def red_box_container() -> Any:
    """An assembled Exudyn ``SystemContainer`` of one red 1 m box at the origin (the smallest scene to render)."""
    import exudyn as exu
    import exudyn.graphics as graphics
    from exudyn.itemInterface import ObjectGround, VObjectGround

    container = exu.SystemContainer()
    mbs = container.AddSystem()
    box = graphics.Brick(size=[1.0, 1.0, 1.0], color=[1.0, 0.0, 0.0, 1.0])
    mbs.AddObject(ObjectGround(name="probe_box", visualization=VObjectGround(graphicsData=[box])))
    mbs.Assemble()
    return container


def probe_child() -> None:
    """The round trip :func:`probe_display` runs in its child process: start Exudyn's OpenGL renderer on
    ``$DISPLAY``, draw a red box on a white background, read the image back and check it."""
    import numpy as np

    container = red_box_container()
    settings = container.visualizationSettings
    settings.general.graphicsUpdateInterval = 0.005
    settings.general.showSolverInformation = False
    settings.general.useGradientBackground = False
    settings.general.backgroundColor = [1.0, 1.0, 1.0, 1.0]
    settings.view0.window.renderWindowSize = [64, 48]
    if not container.renderer.Start():
        sys.exit("renderer.Start() returned False")
    try:
        container.renderer.DoIdleTasks(waitSeconds=0.02)
        image = np.asarray(container.renderer.RedrawAndGetImage(useRaytracer=False))
    finally:
        container.renderer.Stop()
    if image.ndim != 3 or image.shape[:2] != (48, 64):
        sys.exit(f"image of shape {image.shape}, expected (48, 64, 3)")
    red = (image[..., 0] > 150) & (image[..., 1] < 100) & (image[..., 2] < 100)
    white = (image[..., :3] > 200).all(axis=-1)
    if not (red.any() and white.any()):
        sys.exit(f"the image read back does not show the red box on white ({int(red.sum())} red, "
                 f"{int(white.sum())} white pixels)")
    print(_PROBE_OK, flush=True)


def _terminate_with_parent() -> None:
    """In the Xvfb child on Linux: receive SIGTERM when the Python process dies (even by SIGABRT)."""
    try:
        import ctypes
        import signal

        ctypes.CDLL("libc.so.6", use_errno=True).prctl(1, int(signal.SIGTERM))  # PR_SET_PDEATHSIG
    except (OSError, AttributeError):
        pass


def xvfb_path() -> str | None:
    """Path of the ``Xvfb`` executable on PATH, or None."""
    return shutil.which("Xvfb")


@dataclass
class VirtualDisplay:
    """A private Xvfb server for the lifetime of a ``with`` block; sets ``DISPLAY`` meanwhile.

    Xvfb picks a free display number itself (``-displayfd``) and reports it once it accepts connections.
    On exit the server is stopped and ``DISPLAY`` restored.

    Attributes
    ----------
    width, height : int
        Screen size of the virtual display, pixels (the render window must fit in it).
    startup_timeout_s : float
        How long to wait for Xvfb to report its display number, s.
    display : str
        The ``DISPLAY`` string of the running server (``":N"``), set on entry.
    """

    width: int = 1920
    height: int = 1200
    startup_timeout_s: float = 10.0
    display: str = field(default="", init=False)
    _process: subprocess.Popen | None = field(default=None, init=False, repr=False)
    _read_fd: int | None = field(default=None, init=False, repr=False)
    _saved_display: str | None = field(default=None, init=False, repr=False)

    def __enter__(self) -> "VirtualDisplay":
        executable = xvfb_path()
        if executable is None:
            raise DisplayError("Xvfb is not installed (Debian: apt-get install xvfb xauth)")
        if self.width < 16 or self.height < 16:
            raise HbexuInputError(f"virtual display size must be >= 16 x 16 pixels, got {self.width} x {self.height}")
        read_fd, write_fd = os.pipe()
        self._read_fd = read_fd
        try:
            self._process = subprocess.Popen(
                [executable, "-displayfd", str(write_fd), "-screen", "0", f"{self.width}x{self.height}x24",
                 "-nolisten", "tcp", "-noreset"],
                pass_fds=(write_fd,), stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
                stderr=subprocess.DEVNULL, preexec_fn=_terminate_with_parent)
        finally:
            os.close(write_fd)
        number = self._wait_for_number()
        self.display = f":{number}"
        if not display_answers(self.display):
            self._stop()
            raise DisplayError(f"Xvfb reported display {self.display} but it does not accept connections")
        self._saved_display = os.environ.get("DISPLAY")
        os.environ["DISPLAY"] = self.display
        return self

    def _wait_for_number(self) -> str:
        import select

        assert self._read_fd is not None and self._process is not None
        deadline = time.monotonic() + self.startup_timeout_s
        text = b""
        while not text.endswith(b"\n"):
            remaining = deadline - time.monotonic()
            ready, _, _ = select.select([self._read_fd], [], [], max(remaining, 0.0))
            if not ready or self._process.poll() is not None:
                self._stop()
                raise DisplayError(f"Xvfb did not report a display within {self.startup_timeout_s} s")
            chunk = os.read(self._read_fd, 64)
            if not chunk:
                self._stop()
                raise DisplayError("Xvfb closed its display pipe without reporting a display")
            text += chunk
        return text.decode().strip()

    def _stop(self) -> None:
        if self._process is not None and self._process.poll() is None:
            self._process.terminate()
            try:
                self._process.wait(timeout=5.0)
            except subprocess.TimeoutExpired:
                self._process.kill()
                self._process.wait()
        self._process = None
        if self._read_fd is not None:
            os.close(self._read_fd)
            self._read_fd = None

    def __exit__(self, *exc: object) -> None:
        self._stop()
        if self._saved_display is None:
            os.environ.pop("DISPLAY", None)
        else:
            os.environ["DISPLAY"] = self._saved_display

"""A stored motion: global poses of the 15 segments over time, and its ``poses.npz`` file format.

``poses.npz`` (numpy ``savez``, loaded with ``allow_pickle=False``) holds

- ``time_s`` : (N,) float, strictly increasing time, s;
- ``<segment>_position_m`` : (N, 3) float, global position of the segment CG (the frame origin), m;
- ``<segment>_rotation`` : (N, 3, 3) float, rotation matrix from the segment frame to the global frame;
- optionally ``stature_m`` and ``mass_kg`` : scalars, the subject the motion belongs to;
- optionally ``vehicle_position_m`` : (N, 3) float, global position of the vehicle's reference point (the
  vehicle frame origin: on the road below the foremost bumper point), m. The vehicle does not rotate: its
  frame axes are the global axes (x direction of travel, y left, z up), so this track places its whole mesh
  (:func:`hbexu.vehicles.mesh.vehicle_mesh`);
- optionally ``vehicle`` : a string, which vehicle that is (a shipped name or a vehicle file; without it,
  the seed's flat-front van).

for every segment of :data:`hbexu.SEGMENT_NAMES` (global frame: z up; the standing subject faces +x).

A motion is refused when its poses are not those of a body: non-finite, further than
:data:`MAX_POSITION_M` from the origin, or with a segment further than :data:`MAX_SEGMENT_SPREAD_M` from
the pelvis (a diverged run). A ``poses.npz`` in a result folder is read only as part of a complete result
(:func:`hbexu.results.read_result_document`), and of a failed run only when asked.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType
from typing import Mapping, Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray

from hbexu.bodies.pose import SegmentPose
from hbexu.bodies.segments import SEGMENT_NAMES
from hbexu.errors import HbexuInputError

POSES_FILE = "poses.npz"
VEHICLE_TRACK = "vehicle_position_m"
VEHICLE_NAME = "vehicle"
SCALARS = ("stature_m", "mass_kg")
ROTATION_TOLERANCE = 1e-3
#: the furthest a segment or the vehicle may be from the global origin, m
MAX_POSITION_M = 1.0e4
#: the furthest a segment CG may be from the pelvis CG (about 1.2 m in the tallest subject), m
MAX_SEGMENT_SPREAD_M = 5.0


def _readonly(array: NDArray[np.float64]) -> NDArray[np.float64]:
    array = np.array(array, dtype=float)
    array.setflags(write=False)
    return array


@dataclass(frozen=True)
class Motion:
    """Segment poses over time.

    Attributes
    ----------
    time_s : (N,) float
        Strictly increasing sample times, s.
    positions_m : Mapping[str, (N, 3) float]
        Global CG position of each segment, m.
    rotations : Mapping[str, (N, 3, 3) float]
        Rotation matrix (segment frame to global frame) of each segment.
    stature_m, mass_kg : float or None
        The subject the motion belongs to, when known (m, kg).
    vehicle_position_m : (N, 3) float or None
        Global position of the vehicle frame origin (road level below the foremost bumper point; its axes =
        global axes) at each sample, m; None for a motion without a vehicle.
    """

    time_s: NDArray[np.float64] = field(repr=False)
    positions_m: Mapping[str, NDArray[np.float64]] = field(repr=False)
    rotations: Mapping[str, NDArray[np.float64]] = field(repr=False)
    stature_m: float | None = None
    mass_kg: float | None = None
    vehicle_position_m: NDArray[np.float64] | None = field(default=None, repr=False)
    vehicle: str | None = None

    def __post_init__(self) -> None:
        time = _readonly(self.time_s).reshape(-1)
        if time.size < 1 or not np.all(np.isfinite(time)) or np.any(np.diff(time) <= 0.0):
            raise HbexuInputError(f"motion time_s must be finite and strictly increasing, got {time.size} samples")
        object.__setattr__(self, "time_s", time)
        count = time.size
        positions, rotations = {}, {}
        for name in SEGMENT_NAMES:
            if name not in self.positions_m or name not in self.rotations:
                raise HbexuInputError(f"motion lacks segment {name!r}; needs all of {list(SEGMENT_NAMES)}")
            position = _readonly(self.positions_m[name])
            rotation = _readonly(self.rotations[name])
            if position.shape != (count, 3) or rotation.shape != (count, 3, 3):
                raise HbexuInputError(f"motion segment {name!r}: positions must be ({count}, 3) and rotations "
                                      f"({count}, 3, 3), got {position.shape} and {rotation.shape}")
            if not (np.all(np.isfinite(position)) and np.all(np.isfinite(rotation))):
                raise HbexuInputError(f"motion segment {name!r}: poses must be finite")
            error = np.abs(np.einsum("nji,njk->nik", rotation, rotation) - np.eye(3)).max()
            if error > ROTATION_TOLERANCE or np.any(np.linalg.det(rotation) <= 0.0):
                raise HbexuInputError(f"motion segment {name!r}: rotations must be proper orthonormal matrices, "
                                      f"max |R^T R - I| = {error:.2e} (allowed {ROTATION_TOLERANCE})")
            positions[name], rotations[name] = position, rotation
        for name, position in positions.items():
            distance = np.abs(position).max(axis=1)
            spread = np.linalg.norm(position - positions["pelvis"], axis=1)
            for values, limit, what in ((distance, MAX_POSITION_M, "from the origin"),
                                        (spread, MAX_SEGMENT_SPREAD_M, "from the pelvis")):
                beyond = np.flatnonzero(values > limit)
                if beyond.size:
                    i = int(beyond[0])
                    raise HbexuInputError(
                        f"motion segment {name!r} is {values[i]:.3g} m {what} at sample {i} (t = {time[i]:.6g} s), "
                        f"beyond {limit:g} m: not the pose of a body (a diverged run?)")
        unknown = sorted((set(self.positions_m) | set(self.rotations)) - set(SEGMENT_NAMES))
        if unknown:
            raise HbexuInputError(f"motion has unknown segment(s) {unknown}; allowed: {list(SEGMENT_NAMES)}")
        object.__setattr__(self, "positions_m", MappingProxyType(positions))
        object.__setattr__(self, "rotations", MappingProxyType(rotations))
        for name in ("stature_m", "mass_kg"):
            value = getattr(self, name)
            if value is not None and not (np.isfinite(value) and value > 0.0):
                raise HbexuInputError(f"motion {name} must be > 0 or None, got {value}")
        if self.vehicle_position_m is not None:
            van = _readonly(self.vehicle_position_m)
            if van.shape != (count, 3):
                raise HbexuInputError(f"motion vehicle_position_m must have shape ({count}, 3) (one global position "
                                      f"per sample, m), got {van.shape}")
            bad = np.flatnonzero(~np.all(np.isfinite(van), axis=1))
            if bad.size:
                raise HbexuInputError(f"motion vehicle_position_m must be finite, got {van[bad[0]].tolist()} at "
                                      f"sample {int(bad[0])} ({bad.size} non-finite sample(s))")
            far = np.flatnonzero(np.abs(van).max(axis=1) > MAX_POSITION_M)
            if far.size:
                raise HbexuInputError(f"motion vehicle_position_m is {van[far[0]].tolist()} m at sample {int(far[0])}, "
                                      f"beyond {MAX_POSITION_M:g} m from the origin")
            object.__setattr__(self, "vehicle_position_m", van)

    @property
    def has_vehicle(self) -> bool:
        """Whether the motion carries a vehicle track (``vehicle_position_m``)."""
        return self.vehicle_position_m is not None

    @property
    def frame_count(self) -> int:
        """Number of samples N."""
        return int(self.time_s.size)

    def at_times(self, times_s: ArrayLike) -> "Motion":
        """The motion at the given times (s, within the stored span): positions (and the vehicle track) linearly
        interpolated between the two stored samples around each time, rotations by spherical linear
        interpolation (slerp); a time equal to a sample time gives that sample exactly.

        Raises
        ------
        HbexuInputError
            When a time is not finite or lies outside ``[time_s[0], time_s[-1]]``, or the times do not increase.
        """
        from scipy.spatial.transform import Rotation, Slerp

        wanted = np.asarray(times_s, dtype=float).reshape(-1)
        first, last = float(self.time_s[0]), float(self.time_s[-1])
        if wanted.size == 0 or not np.all(np.isfinite(wanted)):
            raise HbexuInputError(f"motion times must be one or more finite numbers (s), got {wanted.tolist()}")
        outside = [float(t) for t in wanted if not first - 1e-12 <= t <= last + 1e-12]
        if outside:
            raise HbexuInputError(f"time(s) {outside} s outside the motion, which runs from {first:.6g} s to "
                                  f"{last:.6g} s")
        wanted = np.clip(wanted, first, last)
        if self.frame_count == 1:
            index = np.zeros(wanted.size, dtype=int)
            return Motion(wanted, {n: p[index] for n, p in self.positions_m.items()},
                          {n: r[index] for n, r in self.rotations.items()}, self.stature_m, self.mass_kg,
                          None if self.vehicle_position_m is None else self.vehicle_position_m[index], self.vehicle)

        def linear(values: NDArray[np.float64]) -> NDArray[np.float64]:
            return np.column_stack([np.interp(wanted, self.time_s, values[:, k]) for k in range(values.shape[1])])

        positions = {name: linear(values) for name, values in self.positions_m.items()}
        rotations = {name: Slerp(self.time_s, Rotation.from_matrix(values))(wanted).as_matrix()
                     for name, values in self.rotations.items()}
        track = None if self.vehicle_position_m is None else linear(self.vehicle_position_m)
        return Motion(wanted, positions, rotations, self.stature_m, self.mass_kg, track, self.vehicle)

    def poses(self, index: int) -> dict[str, SegmentPose]:
        """Segment poses of sample ``index``."""
        if not -self.frame_count <= index < self.frame_count:
            raise HbexuInputError(f"motion sample index must be in [0, {self.frame_count}), got {index}")
        return {name: SegmentPose(np.array(self.positions_m[name][index]), np.array(self.rotations[name][index]))
                for name in SEGMENT_NAMES}


def motion_from_poses(time_s: ArrayLike, poses: Sequence[Mapping[str, SegmentPose]], *,
                      stature_m: float | None = None, mass_kg: float | None = None,
                      vehicle_position_m: ArrayLike | None = None, vehicle: str | None = None) -> Motion:
    """A motion from one pose mapping (segment -> :class:`SegmentPose`) per sample time.

    ``vehicle_position_m`` (N, 3), m, is the optional vehicle track (global position of the vehicle frame
    origin) and ``vehicle`` which vehicle it is (a shipped name or a vehicle file).
    """
    if not poses:
        raise HbexuInputError("motion_from_poses needs at least one pose sample")
    missing = [n for n in SEGMENT_NAMES if any(n not in p for p in poses)]
    if missing:
        raise HbexuInputError(f"pose samples lack segment(s) {sorted(set(missing))}")
    positions = {n: np.array([p[n].position_m for p in poses]) for n in SEGMENT_NAMES}
    rotations = {n: np.array([p[n].rotation for p in poses]) for n in SEGMENT_NAMES}
    track = None if vehicle_position_m is None else np.asarray(vehicle_position_m, dtype=float)
    return Motion(np.asarray(time_s, dtype=float), positions, rotations, stature_m, mass_kg, track, vehicle)


def save_motion(path: Path | str, motion: Motion) -> Path:
    """Write ``motion`` as a ``poses.npz`` file (format in the module docstring); returns the path."""
    arrays: dict[str, NDArray[np.float64]] = {"time_s": np.asarray(motion.time_s)}
    for name in SEGMENT_NAMES:
        arrays[f"{name}_position_m"] = np.asarray(motion.positions_m[name])
        arrays[f"{name}_rotation"] = np.asarray(motion.rotations[name])
    if motion.stature_m is not None:
        arrays["stature_m"] = np.array(motion.stature_m)
    if motion.mass_kg is not None:
        arrays["mass_kg"] = np.array(motion.mass_kg)
    if motion.vehicle_position_m is not None:
        arrays[VEHICLE_TRACK] = np.asarray(motion.vehicle_position_m)
    if motion.vehicle is not None:
        arrays[VEHICLE_NAME] = np.array(motion.vehicle)
    import io

    from hbexu.files import atomic_write_bytes, output_file

    target = output_file(path, "motion file")
    buffer = io.BytesIO()
    np.savez(buffer, **arrays)
    atomic_write_bytes(target, buffer.getvalue())
    return target


def _poses_bytes(source: Path, allow_failed: bool) -> tuple[bytes, Path]:
    """The bytes of a poses file (and its path); in a result folder, checked as part of the result."""
    from hbexu.results import RESULTS_FILE, read_result_document, result_file_bytes

    if source.is_dir():
        source = source / POSES_FILE
    if source.name == POSES_FILE and (source.parent / RESULTS_FILE).exists():
        document = read_result_document(source.parent, allow_failed)
        return result_file_bytes(source.parent, document, POSES_FILE), source
    if not source.is_file():
        raise HbexuInputError(f"no motion file {str(source)!r} (expected a {POSES_FILE} or a folder holding one)")
    try:
        return source.read_bytes(), source
    except OSError as error:
        raise HbexuInputError(f"motion file {str(source)!r} cannot be read: {error.strerror}") from None


def load_motion(path: Path | str, allow_failed: bool = False) -> Motion:
    """Read a motion from a ``poses.npz`` file, or from a result folder that contains one.

    In a result folder (one with ``results.json``) the file must belong to the complete result; the result
    of a failed run is read only with ``allow_failed``.
    """
    from hbexu.results import load_npz

    data_bytes, source = _poses_bytes(Path(path), allow_failed)
    data = load_npz(data_bytes, str(source))
    keys = set(data)
    if "time_s" not in keys:
        raise HbexuInputError(f"{source}: no array 'time_s'")
    needed = {f"{n}_position_m" for n in SEGMENT_NAMES} | {f"{n}_rotation" for n in SEGMENT_NAMES}
    missing = sorted(needed - keys)
    if missing:
        raise HbexuInputError(f"{source}: missing array(s) {missing[:4]}{' ...' if len(missing) > 4 else ''}")
    optional = {"time_s", VEHICLE_TRACK, VEHICLE_NAME, *SCALARS}
    unknown = sorted(keys - needed - optional)
    if unknown:
        raise HbexuInputError(f"{source}: unknown array(s) {unknown}; allowed besides the segment arrays: "
                              f"{sorted(optional)}")
    scalars: dict[str, float] = {}
    for name in SCALARS:
        if name in keys:
            if data[name].size != 1 or data[name].dtype.kind not in "iuf":
                raise HbexuInputError(f"{source}: {name} must be a number, got {data[name].dtype} of shape "
                                      f"{data[name].shape}")
            scalars[name] = float(data[name])
    track = data[VEHICLE_TRACK] if VEHICLE_TRACK in keys else None
    vehicle = None
    if VEHICLE_NAME in keys:
        if data[VEHICLE_NAME].size != 1 or data[VEHICLE_NAME].dtype.kind != "U":
            raise HbexuInputError(f"{source}: {VEHICLE_NAME} must be a string, got {data[VEHICLE_NAME].dtype}")
        vehicle = str(data[VEHICLE_NAME])
    try:
        return Motion(data["time_s"], {n: data[f"{n}_position_m"] for n in SEGMENT_NAMES},
                      {n: data[f"{n}_rotation"] for n in SEGMENT_NAMES}, vehicle_position_m=track, vehicle=vehicle, **scalars)
    except (HbexuInputError, ValueError, TypeError) as error:
        raise HbexuInputError(f"{source}: {error}") from None

"""Visual triangle meshes of the 15 segments, lofted from the mesh-shape tables and the subject's data.

Each mesh is a closed, outward-oriented triangle surface in its segment frame (origin at the CG; standing:
x forward, y to the subject's left, z up), in metres. Its axis runs between the segment's joint centres
(or its contact-ellipsoid extremes) and its cross-sections are fractions of the segment's GEBOD contact
ellipsoid, so a scaled subject gets proportionally scaled meshes. The meshes are visual only: masses and
inertias of the model come from the segment tables.

The meshes of the default subject (:func:`hbexu.make_subject`, 1.79 m, 77 kg) are shipped as Wavefront
OBJ files in ``hbexu/data/meshes/`` (written by ``scripts/make_meshes.py``, which also writes the same
files to the repository's ``meshes/`` folder); :func:`load_segment_mesh` reads them.
"""

from __future__ import annotations

import io
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import TYPE_CHECKING, Mapping

import numpy as np
from numpy.typing import NDArray

from hbexu.bodies.segments import SEGMENT_NAMES, lateral_sign, side_free_name
from hbexu.errors import HbexuInputError
from hbexu.geometry.loft import RingStack, loft
from hbexu.geometry.shapes import SegmentShape, anchor_point_m, segment_shapes
from hbexu.subject import Subject

if TYPE_CHECKING:
    import trimesh

RING_SPACING_M = 0.008
POINTS_PER_RING = 40
CAP_RINGS = 7
MESH_DATA_FOLDER = "meshes"
OBJ_DECIMALS = 6


@dataclass(frozen=True)
class MeshFrame:
    """The loft axis of one segment mesh in its segment frame.

    Attributes
    ----------
    start_m, end_m : (3,) float
        Axis anchors (t = 0 and t = 1) in the segment frame, m.
    axis : (3,) float
        Unit normal of the cross-sections (a segment-frame axis, pointing from start to end).
    p_direction : (3,) float
        Unit direction of the sections' ``p`` extents (segment x, or z for the feet).
    p_scale_m, q_scale_m : float
        Ellipsoid semi-axes along ``p`` and along y: the units of the shape table, m.
    lateral : (3,) float
        Unit vector towards the segment's body side (zero for central segments).
    """

    start_m: NDArray[np.float64]
    end_m: NDArray[np.float64]
    axis: NDArray[np.float64]
    p_direction: NDArray[np.float64]
    p_scale_m: float
    q_scale_m: float
    lateral: NDArray[np.float64]

    def point(self, t: NDArray[np.float64]) -> NDArray[np.float64]:
        """Axis points at the parameters ``t``, shape (N, 3), m."""
        return self.start_m + np.outer(np.asarray(t, dtype=float).reshape(-1), self.end_m - self.start_m)

    def parameter(self, points_m: NDArray[np.float64]) -> NDArray[np.float64]:
        """Axis parameter ``t`` of the section planes through ``points_m`` (N, 3), shape (N,)."""
        span = float((self.end_m - self.start_m) @ self.axis)
        return (np.asarray(points_m, dtype=float).reshape(-1, 3) @ self.axis - self.start_m @ self.axis) / span


def mesh_frame(subject: Subject, segment: str, shape: SegmentShape) -> MeshFrame:
    """The loft axis of ``segment`` from its shape's anchors."""
    params = subject.segment(segment)
    start = anchor_point_m(subject, segment, shape.start)
    end = anchor_point_m(subject, segment, shape.end)
    index = {"x": 0, "z": 2}[shape.normal]
    span = end[index] - start[index]
    if abs(span) < 1e-6:
        raise HbexuInputError(f"segment {segment!r}: mesh axis {shape.start!r} -> {shape.end!r} has no extent "
                              f"along {shape.normal}")
    axis = np.zeros(3)
    axis[index] = np.sign(span)
    p_index = 0 if shape.normal == "z" else 2
    p_direction = np.zeros(3)
    p_direction[p_index] = 1.0
    semi = params.ellipsoid_semi_axes_m
    return MeshFrame(start, end, axis, p_direction, float(semi[p_index]), float(semi[1]),
                     np.array([0.0, lateral_sign(segment), 0.0]))


def _rings(frame: MeshFrame, shape: SegmentShape, length_factor: float) -> tuple[RingStack, float, float]:
    from scipy.interpolate import PchipInterpolator

    ts = shape.column("t")
    # ring count from the unscaled length, so that a scaled subject gets an exactly scaled mesh
    length = abs(float((frame.end_m - frame.start_m) @ frame.axis)) * (ts[-1] - ts[0]) / length_factor
    count = max(8, int(np.ceil(length / RING_SPACING_M)) + 1)
    samples = np.linspace(ts[0], ts[-1], count)

    def curve(name: str) -> NDArray[np.float64]:
        return PchipInterpolator(ts, shape.column(name))(samples)

    centres = (frame.point(samples) + np.outer(curve("offset_p") * frame.p_scale_m, frame.p_direction)
               + np.outer(curve("offset_lateral") * frame.q_scale_m, frame.lateral))
    axial = centres @ frame.axis
    stack = RingStack(axial_m=axial, centre_m=centres, p_pos_m=curve("extent_p_pos") * frame.p_scale_m,
                      p_neg_m=curve("extent_p_neg") * frame.p_scale_m, q_m=curve("extent_q") * frame.q_scale_m,
                      exponent=curve("exponent"))
    poles = frame.point(np.array([shape.start_pole_t, shape.end_pole_t])) @ frame.axis
    return stack, float(poles[0]), float(poles[1])


def _check_segment(segment: str) -> None:
    if segment not in SEGMENT_NAMES:
        raise HbexuInputError(f"unknown segment {segment!r}; allowed: {list(SEGMENT_NAMES)}")


def segment_mesh(subject: Subject, segment: str,
                 shapes: Mapping[str, SegmentShape] | None = None) -> "trimesh.Trimesh":
    """The visual mesh of one segment of ``subject``, in its segment frame, m.

    Parameters
    ----------
    subject : Subject
        Body description; the mesh follows its joint centres and contact ellipsoids.
    segment : str
        One of :data:`hbexu.SEGMENT_NAMES`.
    shapes : Mapping[str, SegmentShape], optional
        Mesh shapes by side-free name; the shipped tables by default.

    Returns
    -------
    trimesh.Trimesh
        Closed triangle mesh with outward normals (vertices (V, 3) float, m; faces (F, 3) int).
    """
    import trimesh

    _check_segment(segment)
    shapes = segment_shapes() if shapes is None else shapes
    shape = shapes[side_free_name(segment)]
    frame = mesh_frame(subject, segment, shape)
    stack, start_pole, end_pole = _rings(frame, shape, subject.length_factor)
    p_direction = frame.p_direction
    vertices, faces, _ = loft(stack, frame.axis, p_direction, start_pole_axial_m=start_pole,
                              end_pole_axial_m=end_pole, points_per_ring=POINTS_PER_RING, cap_rings=CAP_RINGS)
    return trimesh.Trimesh(vertices=vertices, faces=faces, process=False)


def segment_meshes(subject: Subject) -> dict[str, "trimesh.Trimesh"]:
    """The visual meshes of all 15 segments of ``subject``, by segment name."""
    shapes = segment_shapes()
    return {name: segment_mesh(subject, name, shapes) for name in SEGMENT_NAMES}


def vertex_materials(subject: Subject, segment: str, vertices_m: NDArray[np.float64],
                     shapes: Mapping[str, SegmentShape] | None = None) -> tuple[str, ...]:
    """Surface material of each vertex of a segment mesh, from the stations of its shape.

    Each vertex takes the material of the last station at or below its axis parameter ``t`` (the first
    station's below the first station). ``vertices_m`` (V, 3) are in the segment frame, m.
    """
    _check_segment(segment)
    shapes = segment_shapes() if shapes is None else shapes
    shape = shapes[side_free_name(segment)]
    t = mesh_frame(subject, segment, shape).parameter(vertices_m)
    index = np.clip(np.searchsorted(shape.column("t"), t + 1e-9, side="right") - 1, 0, len(shape.stations) - 1)
    names = [s.material for s in shape.stations]
    return tuple(names[i] for i in index)


@dataclass(frozen=True)
class MeshReport:
    """Size of one segment mesh and the density it implies for the segment mass.

    Attributes
    ----------
    segment : str
        Segment name.
    volume_m3 : float
        Enclosed volume of the mesh, m^3.
    mass_kg : float
        Segment mass from the data, kg.
    density_kg_m3 : float
        ``mass_kg / volume_m3``, kg/m^3 (a human body is about 1000-1100 kg/m^3). Meshes of neighbouring
        segments overlap at the joints, so this is an indication, not a measurement.
    extents_m : (3,) float
        Size of the axis-aligned bounding box in the segment frame, m.
    """

    segment: str
    volume_m3: float
    mass_kg: float
    density_kg_m3: float
    extents_m: tuple[float, float, float]


def mesh_report(subject: Subject, meshes: Mapping[str, "trimesh.Trimesh"] | None = None) -> tuple[MeshReport, ...]:
    """Volume and implied density of every segment mesh of ``subject``."""
    meshes = segment_meshes(subject) if meshes is None else meshes
    reports = []
    for name in SEGMENT_NAMES:
        mesh = meshes[name]
        mass = subject.segment(name).mass_kg
        volume = float(mesh.volume)
        reports.append(MeshReport(name, volume, mass, mass / volume, tuple(float(e) for e in mesh.extents)))
    return tuple(reports)


def obj_text(mesh: "trimesh.Trimesh", header_lines: tuple[str, ...]) -> str:
    """Wavefront OBJ text of a mesh (vertices ``v``, 1-based triangles ``f``) after ``#`` header lines."""
    out = io.StringIO()
    for line in header_lines:
        out.write(f"# {line}\n")
    np.savetxt(out, np.asarray(mesh.vertices), fmt=f"v %.{OBJ_DECIMALS}f %.{OBJ_DECIMALS}f %.{OBJ_DECIMALS}f")
    np.savetxt(out, np.asarray(mesh.faces) + 1, fmt="f %d %d %d")
    return out.getvalue()


def parse_obj(text: str, source: str) -> "trimesh.Trimesh":
    """A triangle mesh from OBJ text with ``v`` and triangular ``f`` lines (other lines ignored)."""
    import trimesh

    vertices, faces = [], []
    for number, line in enumerate(text.splitlines(), start=1):
        parts = line.split()
        if not parts or parts[0] not in ("v", "f"):
            continue
        if parts[0] == "v" and len(parts) == 4:
            vertices.append([float(p) for p in parts[1:]])
        elif parts[0] == "f" and len(parts) == 4:
            faces.append([int(p.split("/")[0]) - 1 for p in parts[1:]])
        else:
            raise HbexuInputError(f"{source}: line {number}: expected 'v x y z' or a triangle 'f i j k', got {line!r}")
    if not vertices or not faces:
        raise HbexuInputError(f"{source}: no vertices or faces")
    return trimesh.Trimesh(vertices=np.array(vertices), faces=np.array(faces), process=False)


def mesh_header(subject: Subject, segment: str, mesh: "trimesh.Trimesh") -> tuple[str, ...]:
    """Provenance, unit and frame lines written at the top of a mesh file."""
    return (
        f"hbexu visual mesh of segment {segment}",
        f"subject: {subject.name} (stature {subject.stature_m:.3f} m, mass {subject.mass_kg:.1f} kg)",
        "generated by scripts/make_meshes.py from hbexu/data/mesh_axes.csv and hbexu/data/mesh_sections.csv "
        "(lofted superelliptic sections sized by the GEBOD joint centres and contact ellipsoids)",
        "units: m; frame: hbexu segment frame, origin at the segment CG, standing: x forward, y left, z up",
        f"closed triangle surface, outward normals, {len(mesh.vertices)} vertices, {len(mesh.faces)} triangles; "
        "visual only (masses and inertias come from the segment tables)",
    )


def shipped_mesh_text(segment: str) -> str:
    """Text of the shipped OBJ file of one segment of the default subject."""
    _check_segment(segment)
    path = resources.files("hbexu.data").joinpath(MESH_DATA_FOLDER, f"{segment}.obj")
    if not path.is_file():
        raise HbexuInputError(f"no shipped mesh for segment {segment!r} (hbexu/data/{MESH_DATA_FOLDER}/{segment}.obj); "
                              "run scripts/make_meshes.py")
    return path.read_text(encoding="utf-8")


def load_segment_mesh(segment: str, subject: Subject | None = None) -> "trimesh.Trimesh":
    """The visual mesh of ``segment``: the shipped file for the default subject, else generated.

    With ``subject=None`` the mesh of the default subject (1.79 m, 77 kg) is read from the package data
    (works for an installed package); with a subject it is generated by :func:`segment_mesh`.
    """
    if subject is not None:
        return segment_mesh(subject, segment)
    return parse_obj(shipped_mesh_text(segment), f"hbexu/data/{MESH_DATA_FOLDER}/{segment}.obj")

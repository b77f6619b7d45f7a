"""Exudyn body graphics of the segment meshes and contact spheres, and a floor graphic.

Graphics are attached to the rigid bodies of an assembled :class:`hbexu.HumanModel` (after
:func:`hbexu.build_model`, before ``mbs.Assemble()``), in each body's segment frame, so they move with the
bodies. Contact spheres are drawn as body graphics (Exudyn's ``visualizationSettings.contact.showSpheres``
costs about 1 s per frame).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from types import MappingProxyType
from typing import TYPE_CHECKING, Any, Mapping

import numpy as np

from hbexu.contact.spheres import ContactSphere, contact_spheres
from hbexu.errors import HbexuInputError
from hbexu.geometry.meshes import segment_meshes, vertex_materials
from hbexu.geometry.shapes import MATERIALS, segment_shapes

if TYPE_CHECKING:
    import trimesh

    from hbexu.assembly.model import HumanModel
    from hbexu.subject import Subject

RGBA = tuple[float, float, float, float]
#: thickness of the slab under the floor checkerboard, m
FLOOR_SLAB_M = 0.03


def _rgba(value: Any, label: str) -> RGBA:
    try:
        rgba = tuple(float(v) for v in value)
    except (TypeError, ValueError):
        raise HbexuInputError(f"colour {label!r} must be 4 numbers (RGBA in [0, 1]), got {value!r}") from None
    if len(rgba) != 4 or not all(0.0 <= v <= 1.0 for v in rgba):
        raise HbexuInputError(f"colour {label!r} must be 4 numbers (RGBA in [0, 1]), got {value!r}")
    return rgba  # type: ignore[return-value]


DEFAULT_MATERIAL_COLORS: Mapping[str, RGBA] = MappingProxyType({
    "skin": (0.93, 0.74, 0.62, 1.0),
    "hair": (0.32, 0.22, 0.15, 1.0),
    "shirt": (0.27, 0.47, 0.72, 1.0),
    "trousers": (0.25, 0.27, 0.35, 1.0),
    "shoe": (0.30, 0.20, 0.14, 1.0),
})


@dataclass(frozen=True)
class Palette:
    """Colours of the body graphics, RGBA in [0, 1].

    Attributes
    ----------
    materials : Mapping[str, RGBA]
        Colour of each surface material of the mesh-shape table (skin, hair, shirt, trousers, shoe).
    contact : RGBA
        Colour of the contact spheres.
    body_alpha_with_contact : float
        Opacity of the segment meshes when the contact spheres are drawn too (0: meshes hidden).
    floor, floor_alternate : RGBA
        The two colours of the floor's checkerboard.
    floor_edge : RGBA
        The floor slab below the checkerboard (seen edge-on in front and side views).
    """

    materials: Mapping[str, RGBA] = field(default_factory=lambda: DEFAULT_MATERIAL_COLORS)
    contact: RGBA = (0.95, 0.45, 0.10, 1.0)
    body_alpha_with_contact: float = 0.35
    floor: RGBA = (0.86, 0.87, 0.89, 1.0)
    floor_alternate: RGBA = (0.80, 0.81, 0.84, 1.0)
    floor_edge: RGBA = (0.80, 0.82, 0.86, 1.0)

    def __post_init__(self) -> None:
        missing = [m for m in MATERIALS if m not in self.materials]
        if missing:
            raise HbexuInputError(f"palette needs colours for materials {list(MATERIALS)}, missing {missing}")
        object.__setattr__(self, "materials", MappingProxyType(
            {m: _rgba(self.materials[m], m) for m in MATERIALS}))
        for name in ("contact", "floor", "floor_alternate", "floor_edge"):
            object.__setattr__(self, name, _rgba(getattr(self, name), name))
        if not 0.0 <= self.body_alpha_with_contact <= 1.0:
            raise HbexuInputError(f"body_alpha_with_contact must be in [0, 1], got {self.body_alpha_with_contact}")


def mesh_graphics(subject: "Subject", segment: str, mesh: "trimesh.Trimesh", palette: Palette,
                  alpha: float = 1.0) -> dict:
    """Exudyn ``TriangleList`` graphics of one segment mesh with per-vertex material colours and smooth normals."""
    import exudyn.graphics as graphics

    names = vertex_materials(subject, segment, np.asarray(mesh.vertices), segment_shapes())
    colours = np.array([palette.materials[n] for n in names], dtype=float)
    colours[:, 3] *= alpha
    return graphics.FromPointsAndTrigs(np.asarray(mesh.vertices), np.asarray(mesh.faces), colours,
                                       normals=np.asarray(mesh.vertex_normals))


def sphere_graphics(spheres: tuple[ContactSphere, ...], colour: RGBA) -> dict:
    """Exudyn ``Spheres`` graphics of a segment's contact spheres (segment frame)."""
    import exudyn.graphics as graphics

    return graphics.Spheres(points=np.array([s.centre_m for s in spheres]),
                            radii=[s.radius_m for s in spheres], colors=list(colour), nTiles=16)


def segment_graphics(subject: "Subject", *, contact: bool = False, meshes: bool = True,
                     palette: Palette | None = None) -> dict[str, list]:
    """Graphics lists of all segments in their segment frames, by segment name.

    ``meshes`` draws the visual meshes (semi-transparent when ``contact`` is also drawn); ``contact``
    draws the contact spheres of :func:`hbexu.contact.spheres.contact_spheres`.
    """
    palette = palette or Palette()
    if not (meshes or contact):
        raise HbexuInputError("segment_graphics needs meshes=True or contact=True, got both False")
    result: dict[str, list] = {name: [] for name in subject.segments}
    if meshes:
        alpha = palette.body_alpha_with_contact if contact else 1.0
        for name, mesh in segment_meshes(subject).items():
            if alpha > 0.0:
                result[name].append(mesh_graphics(subject, name, mesh, palette, alpha))
    if contact:
        for name, spheres in contact_spheres(subject).items():
            result[name].append(sphere_graphics(spheres, palette.contact))
    return result


def attach_segment_graphics(mbs: Any, model: "HumanModel", *, contact: bool = False, meshes: bool = True,
                            palette: Palette | None = None) -> None:
    """Give every body of ``model`` its segment graphics; call after ``build_model``, before ``mbs.Assemble()``.

    Parameters
    ----------
    mbs : exudyn.MainSystem
        The system holding the model.
    model : HumanModel
        The assembled model (:func:`hbexu.build_model`).
    contact : bool
        Also draw the contact spheres (the meshes then become semi-transparent).
    meshes : bool
        Draw the visual meshes.
    palette : Palette, optional
        Colours; :class:`Palette` defaults.
    """
    for name, items in segment_graphics(model.subject, contact=contact, meshes=meshes, palette=palette).items():
        mbs.SetObjectParameter(model.body(name), "VgraphicsData", items)


def add_floor_graphics(mbs: Any, *, centre_m: tuple[float, float] = (0.0, 0.0), floor_z_m: float = 0.0,
                       size_m: float = 4.0, tiles: int = 8, palette: Palette | None = None,
                       name: str = "floor_graphics") -> Any:
    """Add a ground object showing a checkerboard floor (square of ``size_m``, m, at height ``floor_z_m``) on a
    slab :data:`FLOOR_SLAB_M` thick, so that the floor shows as a band in views along it (front, side).

    The checkerboard is centred at ``centre_m`` (global x, y, m); returns the Exudyn object index.
    """
    import exudyn.graphics as graphics
    from exudyn.itemInterface import ObjectGround, VObjectGround

    if not size_m > 0.0 or tiles < 1:
        raise HbexuInputError(f"floor size must be > 0 m and tiles >= 1, got {size_m} m, {tiles}")
    palette = palette or Palette()
    x, y = (float(v) for v in centre_m)
    board = graphics.CheckerBoard(point=[x, y, floor_z_m - 0.0005], normal=[0, 0, 1], size=size_m,
                                  color=list(palette.floor), alternatingColor=list(palette.floor_alternate),
                                  nTiles=tiles)
    slab = graphics.Brick(centerPoint=[x, y, floor_z_m - 0.001 - 0.5 * FLOOR_SLAB_M],
                          size=[size_m, size_m, FLOOR_SLAB_M], color=list(palette.floor_edge))
    return mbs.AddObject(ObjectGround(name=name, visualization=VObjectGround(graphicsData=[board, slab])))

"""Exudyn graphics of a vehicle for images: the front mesh coloured by zone, plus side windows, headlamps
and front wheels.

The mesh is :func:`hbexu.vehicles.mesh.vehicle_mesh` (vehicle frame: origin on the road below the foremost
bumper point, x direction of travel, y left, z up, m), drawn flat-shaded with one colour per front zone
(paint, glass for the windscreen zones, dark bumper). Side windows (between the windscreen and the roof),
headlamps (on a van's front panel or a car's bonnet leading edge) and wheels are decoration derived from
the profile; they are not part of the contact model. The graphics sit on a ground object whose reference
position is the vehicle frame origin, moved per image with :func:`place_vehicle_graphics` (the vehicle
does not rotate).
"""

from __future__ import annotations

from dataclasses import dataclass
from types import MappingProxyType
from typing import Any, Mapping

import numpy as np
from numpy.typing import ArrayLike, NDArray

from hbexu.errors import HbexuInputError
from hbexu.geometry.graphics import _rgba
from hbexu.vehicles.catalog import load_vehicle
from hbexu.vehicles.mesh import vehicle_mesh
from hbexu.vehicles.profile import VehicleGeometry

RGBA = tuple[float, float, float, float]

#: which :class:`VehiclePalette` colour each vehicle front zone gets (regions not listed are painted)
REGION_FINISH: Mapping[str, str] = MappingProxyType({
    "bumper": "bumper",
    "windscreen": "glass",
    "windscreen_frame": "glass",
})
#: decoration sizes, m: wheel radius and distance of the wheel centre behind the foremost bumper point
WHEEL_RADIUS_M = 0.31
WHEEL_SETBACK_M = 0.64
WHEEL_WIDTH_M = 0.22
#: side window: inset behind the windscreen line and below the roof header, and its length, m
WINDOW_INSET_M = 0.07
WINDOW_LENGTH_M = 0.75
#: offset of decoration panels off the surface they sit on (avoids z-fighting), m
SURFACE_OFFSET_M = 0.004
#: thickness of the road slab under the floor, m
ROAD_DEPTH_M = 0.06


@dataclass(frozen=True)
class VehiclePalette:
    """Colours of the vehicle graphics, RGBA in [0, 1].

    Attributes
    ----------
    paint : RGBA
        Body paint (front panel, roof header, roof, sides).
    glass : RGBA
        Windscreen zones and side windows (opaque, bluish grey).
    bumper : RGBA
        Bumper (dark plastic).
    tyre, hub, lamp : RGBA
        Wheel tyre and hub, headlamp lenses.
    road : RGBA
        The road slab under the floor (its edge shows the road line in side views).
    """

    paint: RGBA = (0.78, 0.16, 0.13, 1.0)
    glass: RGBA = (0.42, 0.52, 0.62, 1.0)
    bumper: RGBA = (0.17, 0.17, 0.19, 1.0)
    tyre: RGBA = (0.09, 0.09, 0.10, 1.0)
    hub: RGBA = (0.62, 0.63, 0.66, 1.0)
    lamp: RGBA = (0.93, 0.93, 0.86, 1.0)
    road: RGBA = (0.38, 0.39, 0.41, 1.0)

    def __post_init__(self) -> None:
        for name in ("paint", "glass", "bumper", "tyre", "hub", "lamp", "road"):
            object.__setattr__(self, name, _rgba(getattr(self, name), f"vehicle {name}"))

    def region_colour(self, region: str) -> RGBA:
        """Colour of a vehicle front zone (``bumper``, ``windscreen``, ...; others are painted)."""
        return getattr(self, REGION_FINISH.get(region, "paint"))


def _flat_triangles(vertices: NDArray[np.float64], faces: NDArray[np.int64],
                    colours: NDArray[np.float64]) -> dict:
    """Flat-shaded TriangleList: every face gets its own three vertices, the face normal and one colour."""
    import exudyn.graphics as graphics

    corners = vertices[faces].reshape(-1, 3)
    normals = np.cross(vertices[faces[:, 1]] - vertices[faces[:, 0]], vertices[faces[:, 2]] - vertices[faces[:, 0]])
    normals /= np.maximum(np.linalg.norm(normals, axis=1, keepdims=True), 1e-12)
    return graphics.FromPointsAndTrigs(corners, np.arange(corners.shape[0]).reshape(-1, 3),
                                       np.repeat(colours, 3, axis=0), normals=np.repeat(normals, 3, axis=0))


def _panel(corners: ArrayLike, normal: ArrayLike, colour: RGBA) -> dict:
    """A flat quadrilateral (4 corners in order, vehicle frame, m) facing ``normal``."""
    points = np.asarray(corners, dtype=float)
    faces = np.array([[0, 1, 2], [0, 2, 3]])
    n = np.asarray(normal, dtype=float)
    if np.cross(points[1] - points[0], points[2] - points[0]) @ n < 0.0:
        faces = faces[:, ::-1]
    return _flat_triangles(points, faces, np.array([colour, colour]))


def _region_bounds(geometry: VehicleGeometry, region: str) -> tuple[float, float] | None:
    """Heights (z, m) where a profile region starts and ends, or None if the profile lacks it."""
    if region not in geometry.point_regions:
        return None
    start = geometry.point_regions.index(region)
    z = geometry.profile_m[:, 1]
    return float(z[start]), float(z[min(start + 1, len(z) - 1)])


def vehicle_body_graphics(geometry: VehicleGeometry, palette: VehiclePalette) -> dict:
    """The vehicle mesh (vehicle frame) as one flat-shaded TriangleList coloured by front region."""
    vertices, faces, regions = vehicle_mesh(geometry)
    colours = np.array([palette.region_colour(r) for r in regions], dtype=float)
    return _flat_triangles(np.asarray(vertices, dtype=float), np.asarray(faces), colours)


def vehicle_decoration_graphics(geometry: VehicleGeometry, palette: VehiclePalette) -> list[dict]:
    """Side windows, headlamps and front wheels (vehicle frame), both sides; decoration only."""
    import exudyn.graphics as graphics

    items: list[dict] = []
    half = 0.5 * geometry.width_m
    glass_low = _region_bounds(geometry, "windscreen")
    header = _region_bounds(geometry, "roof_header") or _region_bounds(geometry, "roof")
    for side in (1.0, -1.0):
        y = side * (half + SURFACE_OFFSET_M)
        if glass_low is not None and header is not None:
            bottom, top = glass_low[0] + 0.05, header[0] - 0.05
            front_bottom = geometry.front_x_m(bottom) - WINDOW_INSET_M
            front_top = geometry.front_x_m(top) - WINDOW_INSET_M
            rear = front_bottom - WINDOW_LENGTH_M
            items.append(_panel([[front_bottom, y, bottom], [front_top, y, top], [rear, y, top], [rear, y, bottom]],
                                [0.0, side, 0.0], palette.glass))
        axle = [-WHEEL_SETBACK_M, side * (half - WHEEL_WIDTH_M + 0.01), WHEEL_RADIUS_M]
        items.append(graphics.Cylinder(pAxis=axle, vAxis=[0.0, side * WHEEL_WIDTH_M, 0.0], radius=WHEEL_RADIUS_M,
                                       color=list(palette.tyre), nTiles=32))
        items.append(graphics.Cylinder(pAxis=[axle[0], side * (half + 0.01), axle[2]],
                                       vAxis=[0.0, side * 0.006, 0.0], radius=0.55 * WHEEL_RADIUS_M,
                                       color=list(palette.hub), nTiles=24))
        panel = _region_bounds(geometry, "front_panel") or _region_bounds(geometry, "bonnet_leading_edge")
        if panel is not None:
            low = panel[0] + 0.3 * (panel[1] - panel[0])
            high = low + 0.12
            lamp = [[geometry.front_x_m(z) + SURFACE_OFFSET_M, side * y_m, z]
                    for z, y_m in ((low, 0.55 * half), (low, 0.85 * half), (high, 0.85 * half), (high, 0.55 * half))]
            items.append(_panel(lamp, [1.0, 0.0, 0.0], palette.lamp))
    return items


def vehicle_graphics(geometry: VehicleGeometry | None = None, palette: VehiclePalette | None = None) -> list[dict]:
    """All vehicle graphics in the vehicle frame: the region-coloured mesh and its decoration."""
    geometry = geometry or load_vehicle()
    palette = palette or VehiclePalette()
    return [vehicle_body_graphics(geometry, palette), *vehicle_decoration_graphics(geometry, palette)]


def vehicle_framing_points(geometry: VehicleGeometry | None = None) -> NDArray[np.float64]:
    """Points of the vehicle that an image should show (vehicle frame, m, shape (K, 3)): the mesh vertices and the
    road below the wheels."""
    geometry = geometry or load_vehicle()
    vertices = np.asarray(vehicle_mesh(geometry)[0], dtype=float)
    half = 0.5 * geometry.width_m
    road = np.array([[x, y, 0.0] for x in (vertices[:, 0].min(), 0.0) for y in (half, -half)])
    return np.vstack([vertices, road])


def add_vehicle_graphics(mbs: Any, geometry: VehicleGeometry | None = None, palette: VehiclePalette | None = None,
                     name: str = "vehicle_graphics") -> Any:
    """Add a ground object carrying :func:`vehicle_graphics`, its frame origin at the global origin.

    Call before ``mbs.Assemble()``; returns the Exudyn object index for :func:`place_vehicle_graphics`.
    """
    from exudyn.itemInterface import ObjectGround, VObjectGround

    return mbs.AddObject(ObjectGround(name=name, referencePosition=[0.0, 0.0, 0.0],
                                      visualization=VObjectGround(graphicsData=vehicle_graphics(geometry, palette))))


def place_vehicle_graphics(mbs: Any, item: Any, position_m: ArrayLike) -> None:
    """Move the vehicle graphics so that the vehicle frame origin is at ``position_m`` (global, m, shape (3,))."""
    position = np.asarray(position_m, dtype=float).reshape(-1)
    if position.shape != (3,) or not np.all(np.isfinite(position)):
        raise HbexuInputError(f"vehicle position must be 3 finite numbers (global, m), got {position.tolist()}")
    mbs.SetObjectParameter(item, "referencePosition", position.tolist())


def add_road_graphics(mbs: Any, *, centre_m: tuple[float, float], size_m: float, depth_m: float = ROAD_DEPTH_M,
                      palette: VehiclePalette | None = None, name: str = "road_graphics") -> Any:
    """Add a ground object showing a road slab: a square of ``size_m`` (m) centred at ``centre_m`` (global x, y,
    m), its top just below the floor graphic at z = 0 and ``depth_m`` (m) thick; returns the object index."""
    import exudyn.graphics as graphics
    from exudyn.itemInterface import ObjectGround, VObjectGround

    if not (size_m > 0.0 and depth_m > 0.0):
        raise HbexuInputError(f"road size and depth must be > 0 m, got {size_m} m and {depth_m} m")
    palette = palette or VehiclePalette()
    x, y = (float(v) for v in centre_m)
    slab = graphics.Brick(centerPoint=[x, y, -0.002 - 0.5 * depth_m], size=[size_m, size_m, depth_m],
                          color=list(palette.road), addNormals=True)
    return mbs.AddObject(ObjectGround(name=name, visualization=VObjectGround(graphicsData=[slab])))

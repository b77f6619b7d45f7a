"""The road: a rigid horizontal plane z = 0 with friction, touched by every contact sphere of the body."""

from __future__ import annotations

from typing import Any, Callable, Mapping

import numpy as np

from hbexu.bodies.segments import side_free_name
from hbexu.contact.body import road_law
from hbexu.contact.pairs import PairContacts, Sphere, TriangleSurface

#: one triangle covers the road from 50 m behind to 100 m ahead of the origin and 50 m to either side
ROAD_TRIANGLE_M = np.array([[[-50.0, -50.0, 0.0], [150.0, -50.0, 0.0], [-50.0, 150.0, 0.0]]])


def add_road(mbs: Any) -> tuple[Any, Any, TriangleSurface]:
    """The road as an Exudyn ground object; returns (object, marker, contact surface)."""
    from exudyn.itemInterface import MarkerBodyRigid, ObjectGround

    ground = mbs.AddObject(ObjectGround(name="road"))
    marker = mbs.AddMarker(MarkerBodyRigid(name="road_marker", bodyNumber=ground, localPosition=[0.0, 0.0, 0.0]))
    return ground, marker, TriangleSurface("road", marker, None, ROAD_TRIANGLE_M, np.array([7]))


def add_road_pairs(pairs: PairContacts, spheres: Mapping[str, tuple[Sphere, ...]], road: TriangleSurface,
                   friction_shoe: float, friction_body: float, restitution_foot: float,
                   restitution_body: float, curve_scale: Callable[[str], float] = lambda segment: 1.0) -> None:
    """Pairs of every sphere with the road: shoe soles with the shoe friction, the rest of the body with
    the body friction and its curve times ``curve_scale(segment)`` (groups ``head_road`` and ``body_road``)."""
    for segment, segment_spheres in spheres.items():
        foot = side_free_name(segment) == "foot"
        law = road_law(segment, restitution_foot if foot else restitution_body, friction_shoe if foot else friction_body,
                       curve_scale(segment))
        for sphere in segment_spheres:
            pairs.add_sphere_surface(sphere, road, law, "head_road" if segment == "head" else "body_road",
                                     full_pool=True)  # a body lying on the road has every sphere on it
